#!/usr/bin/env bash
# A new user's first hour, checked: in a bare Debian 12 root (debootstrap --variant=minbase:
# no compiler, no python3, no pip), run the README's two commands, tools/demo.sh and
# tools/test.sh, then the README's "a task of your own" block, on a copy of this source tree.
# Whatever they need, tools/setup-deps.sh and tools/vm/setup.sh must install.
#
#   tests/fresh/fresh_debian.sh SOURCE_DIR WORK_DIR
#
# Needs root (debootstrap, chroot, mounts), debootstrap, unshare and the Debian mirror. The
# root is made in WORK_DIR/root and deleted at the end unless RIG_FRESH_KEEP=1. Each stage
# prints a line with its time; the chroot's output is also kept in WORK_DIR/fresh.log.
#
# Environment:
#   RIG_FRESH_MIRROR   the Debian mirror (default http://deb.debian.org/debian)
#   RIG_FRESH_STEPS    which of "demo readme test" to run, in that order (default: all)
#   RIG_FRESH_KEEP=1   keep WORK_DIR/root afterwards
# Passed into the chroot when set, for machines behind a proxy (none of it is needed on an
# ordinary network): http_proxy, https_proxy, no_proxy (and their upper-case forms),
# PIP_INDEX_URL, PIP_EXTRA_INDEX_URL, PIP_TRUSTED_HOST; and PIP_CERT / REQUESTS_CA_BUNDLE /
# SSL_CERT_FILE, whose files (a proxy's CA bundle) are copied in.
set -euo pipefail

[ $# -eq 2 ] || { echo "usage: $0 SOURCE_DIR WORK_DIR" >&2; exit 2; }
src=$(cd "$1" && pwd)
mkdir -p "$2"
work=$(cd "$2" && pwd)
root=$work/root
log=$work/fresh.log
mirror=${RIG_FRESH_MIRROR:-http://deb.debian.org/debian}
steps=${RIG_FRESH_STEPS:-demo readme test}
start=$SECONDS

stage() { printf 'fresh: [%4d s] %s\n' $((SECONDS - start)) "$*"; }
fail() { echo "fresh: FAILED: $*" >&2; exit 1; }

[ "$(id -u)" -eq 0 ] || fail "needs root (debootstrap, chroot and mounts)"
for tool in debootstrap unshare chroot mount findmnt git tar; do
  command -v "$tool" >/dev/null || fail "'$tool' not found (apt-get install debootstrap util-linux git tar)"
done

# Never delete a tree that still has something mounted in it (a bound /dev would go with it).
remove_root() {
  [ -e "$root" ] || return 0
  if findmnt -rn -o TARGET | grep -q "^$root\(/\|$\)"; then
    fail "something is still mounted under $root; not deleting it"
  fi
  rm -rf "$root"
}
cleanup() { [ "${RIG_FRESH_KEEP:-0}" = 1 ] || remove_root; }
trap cleanup EXIT

remove_root
: >"$log"
stage "debootstrap --variant=minbase bookworm from $mirror"
debootstrap --variant=minbase bookworm "$root" "$mirror" >>"$log" 2>&1 ||
  fail "debootstrap (log: $log)"
# Where the test's own machine is: the security and point-release updates too.
cat >"$root/etc/apt/sources.list" <<EOF
deb $mirror bookworm main
deb $mirror bookworm-updates main
deb http://deb.debian.org/debian-security bookworm-security main
EOF
[ -z "${RIG_FRESH_MIRROR:-}" ] || sed -i '$d' "$root/etc/apt/sources.list"
for tool in gcc g++ cmake python3 pip3; do
  ! chroot "$root" sh -c "command -v $tool" >/dev/null 2>&1 || fail "the bare root already has $tool"
done

stage "copying the source tree (tracked and untracked files, as in $src)"
mkdir -p "$root/root/rig"
(cd "$src" && git ls-files -z --cached --others --exclude-standard |
   while IFS= read -r -d '' f; do [ -e "$f" ] && printf '%s\0' "$f"; done |
   tar --null -T - -cf -) | tar -xf - -C "$root/root/rig"

# The environment inside: a clean one, plus whatever proxy settings this machine has.
envs=(HOME=/root PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
      TERM="${TERM:-dumb}" LANG=C.UTF-8 CI="${CI:-}")
for v in http_proxy https_proxy no_proxy HTTP_PROXY HTTPS_PROXY NO_PROXY \
         PIP_INDEX_URL PIP_EXTRA_INDEX_URL PIP_TRUSTED_HOST; do
  [ -z "${!v:-}" ] || envs+=("$v=${!v}")
done
for v in PIP_CERT REQUESTS_CA_BUNDLE SSL_CERT_FILE; do
  if [ -n "${!v:-}" ] && [ -f "${!v}" ]; then
    cp "${!v}" "$root/etc/rig-fresh-$v.pem"
    envs+=("$v=/etc/rig-fresh-$v.pem")
  fi
done

# The README's examples: every ```sh block but the two commands themselves and the one that
# needs a DAQ card. Each block runs as written, in the source directory, after the demo.
awk '/^```sh$/ {inside = 1; block = ""; next}
     /^```$/ && inside {inside = 0
                        if (block !~ /tools\/demo\.sh|--hal comedi/) printf "%s", block; next}
     inside {block = block $0 "\n"}' "$src/README.md" >"$root/root/readme-examples.sh"
[ -s "$root/root/readme-examples.sh" ] || fail "no examples found in README.md"

# The commands run in a private mount namespace: its /proc, /sys and /dev mounts vanish with
# it, whatever happens to this script.
inner=$(cat <<EOF
set -euo pipefail
mount -t proc proc "$root/proc"
mount -t sysfs sys "$root/sys"
mount --rbind /dev "$root/dev"
mount -t tmpfs tmpfs "$root/tmp"
run() { chroot "$root" /usr/bin/env -i ${envs[*]@Q} bash -c "cd /root/rig && \$1"; }
for step in $steps; do
  case \$step in
    demo) echo "fresh: tools/demo.sh"; run "tools/demo.sh" ;;
    test) echo "fresh: tools/test.sh"; run "tools/test.sh" ;;
    readme) echo "fresh: the README's examples (/root/readme-examples.sh)"
            run "bash -ex /root/readme-examples.sh" ;;
  esac
done
EOF
)
stage "running: $steps (output also in $log)"
set +e
unshare --mount --propagation private bash -c "$inner" 2>&1 | tee -a "$log" |
  while IFS= read -r line; do
    case $line in fresh:*) stage "${line#fresh: }" ;; *) printf '%s\n' "$line" ;; esac
  done
status=${PIPESTATUS[0]}
set -e
[ "$status" -eq 0 ] || fail "exit $status in the bare root (log: $log)"
stage "passed"
