#!/usr/bin/env bash
# Runs a command where SocketCAN interfaces vcan0 and vcan1 exist.
#
#   tools/vm/run.sh [options] -- COMMAND [ARGS...]
#
# If the host kernel can create vcan interfaces, COMMAND runs right here with vcan0 and vcan1
# up. Otherwise (this machine: its kernel has no CAN at all) it boots Debian's stock kernel
# under qemu (TCG) with a small initramfs (build-image.sh), which mounts the host's root
# read-only over 9p and chroots into it: COMMAND runs with the host's own binaries, Python and
# can-utils, in the same working directory and environment, against the guest's vcan0/vcan1.
# Each --share DIR (default: the current directory) is writable and mounted at its own path,
# so paths are the same inside and out. Everything else that is writable inside is tmpfs
# (/tmp, /var/tmp, /run, /dev/shm) and is lost at the end.
#
# COMMAND's stdout and stderr come out on run.sh's stdout and stderr; its exit status is
# run.sh's. Harness failures exit 125, a timeout 124, with a message saying what happened.
#
# Options:
#   --share DIR     writable directory inside the VM (repeatable; default: the current one)
#   --timeout SECS  kill the VM (or the host command) after SECS seconds (default 600,
#                   or $RIG_VM_TIMEOUT)
#   --vm            use the VM even if the host has vcan (to test the harness)
#   --host          never use the VM: fail if the host has no vcan
#   --mem MB        guest memory (default 1024, or $RIG_VM_MEM)
#   --smp N         guest CPUs (default 2, or $RIG_VM_SMP)
#   --verbose       show the guest's console (kernel and init messages) on stderr
# Environment: RIG_VM_CACHE (image cache, see build-image.sh), RIG_VM_KEEP=1 (keep the control
# directory with the console log), RIG_VM_VERBOSE=1 (as --verbose).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
me="rig-vm"

usage() {
  sed -n '2,/^set -euo/{/^set -euo/d;s/^# \{0,1\}//;p}' "${BASH_SOURCE[0]}" >&2
  exit 2
}
fail() {  # harness failure: not COMMAND's
  echo "$me: FAILED: $*" >&2
  exit 125
}

shares=()
timeout_s=${RIG_VM_TIMEOUT:-600}
mode=auto
mem=${RIG_VM_MEM:-1024}
smp=${RIG_VM_SMP:-2}
verbose=${RIG_VM_VERBOSE:-0}
while (($#)); do
  case "$1" in
    --share) (($# >= 2)) || usage; shares+=("$2"); shift 2 ;;
    --share=*) shares+=("${1#--share=}"); shift ;;
    --timeout) (($# >= 2)) || usage; timeout_s=$2; shift 2 ;;
    --timeout=*) timeout_s=${1#--timeout=}; shift ;;
    --vm) mode=vm; shift ;;
    --host) mode=host; shift ;;
    --mem) (($# >= 2)) || usage; mem=$2; shift 2 ;;
    --smp) (($# >= 2)) || usage; smp=$2; shift 2 ;;
    --verbose) verbose=1; shift ;;
    --) shift; break ;;
    -h|--help) usage ;;
    *) echo "$me: unknown option '$1' (the command goes after --)" >&2; usage ;;
  esac
done
(($#)) || { echo "$me: no command given" >&2; usage; }
[[ "$timeout_s" =~ ^[0-9]+$ ]] && ((timeout_s > 0)) || fail "--timeout wants a positive number of seconds, not '$timeout_s'"

# --- Host path: the kernel has vcan ------------------------------------------------------
host_has_vcan() {
  command -v ip >/dev/null || return 1
  # Already there (maybe set up by an admin; creating needs root): use them.
  if ip link show dev vcan0 >/dev/null 2>&1 && ip link show dev vcan1 >/dev/null 2>&1; then
    return 0
  fi
  ip link add dev rigtestcan0 type vcan 2>/dev/null || return 1
  ip link delete dev rigtestcan0 2>/dev/null || true
}

run_on_host() {
  local ifc created=()
  for ifc in vcan0 vcan1; do
    if ! ip link show dev "$ifc" >/dev/null 2>&1; then
      ip link add dev "$ifc" type vcan || fail "ip link add dev $ifc type vcan"
      created+=("$ifc")
    fi
    if ! ip link show dev "$ifc" | grep -q '[<,]UP[,>]'; then
      ip link set up dev "$ifc" || fail "ip link set up dev $ifc (needs root)"
    fi
  done
  # timeout(1) puts the command in a process group of its own and, on expiry or on a TERM
  # from us, signals that whole group. In the background so that our traps run at once.
  local rc=0 tpid
  timeout -k 10 "$timeout_s" "$@" <&0 &
  tpid=$!
  trap 'kill -TERM "$tpid" 2>/dev/null; wait "$tpid" 2>/dev/null; echo "$me: interrupted" >&2; exit 130' INT
  trap 'kill -TERM "$tpid" 2>/dev/null; wait "$tpid" 2>/dev/null; echo "$me: terminated" >&2; exit 143' TERM
  wait "$tpid" || rc=$?
  trap - INT TERM
  for ifc in "${created[@]}"; do ip link delete dev "$ifc" 2>/dev/null || true; done
  if ((rc == 124)); then
    echo "$me: TIMEOUT: '$1' did not finish within ${timeout_s}s (--timeout, RIG_VM_TIMEOUT); killed." >&2
  fi
  exit "$rc"
}

if [ "$mode" != vm ] && host_has_vcan; then
  run_on_host "$@"
fi
[ "$mode" != host ] || fail "--host given, but this kernel cannot create vcan interfaces (no CAN support?)"

# --- VM path -------------------------------------------------------------------------------
command -v qemu-system-x86_64 >/dev/null || fail "qemu-system-x86_64 not found: run tools/vm/setup.sh"
[[ "$mem" =~ ^[0-9]+$ ]] || fail "--mem wants megabytes, not '$mem'"
[[ "$smp" =~ ^[0-9]+$ ]] || fail "--smp wants a number of CPUs, not '$smp'"

img=$("$here/build-image.sh") || fail "could not build the VM image (tools/vm/build-image.sh, messages above)"
[ -s "$img/vmlinuz" ] && [ -s "$img/initrd.img" ] || fail "build-image.sh gave $img without vmlinuz/initrd.img"

cwd=$(pwd -P)
((${#shares[@]})) || shares=("$cwd")
share_paths=()
for s in "${shares[@]}"; do
  [ -d "$s" ] || fail "--share $s: not a directory"
  p=$(cd "$s" && pwd -P)
  [ "$p" != / ] || fail "--share /: the whole root cannot be the writable share"
  [[ "$p" != *$'\n'* ]] || fail "--share: a path with a newline is not supported"
  share_paths+=("$p")
done
# Parents before children (a share inside another must be mounted on top of it); no repeats.
mapfile -t share_paths < <(printf '%s\n' "${share_paths[@]}" | awk '{ print length($0) "\t" $0 }' |
                           sort -n -s | cut -f2- | awk '!seen[$0]++')

ctl=$(mktemp -d "${TMPDIR:-/tmp}/rig-vm.XXXXXX") || fail "mktemp -d in ${TMPDIR:-/tmp}"
qpid="" ; readers=()
cleanup() {
  # Never leave qemu behind: timeout(1) passes the TERM on to qemu.
  if [ -n "$qpid" ] && kill -0 "$qpid" 2>/dev/null; then
    kill -TERM "$qpid" 2>/dev/null || true
    wait "$qpid" 2>/dev/null || true
  fi
  local p
  for p in "${readers[@]}"; do kill "$p" 2>/dev/null || true; done
  if [ "${RIG_VM_KEEP:-0}" = 1 ]; then
    echo "$me: kept the control directory $ctl (console.log, qemu.log)" >&2
  else
    rm -rf "$ctl"
  fi
}
trap cleanup EXIT
trap 'echo "$me: interrupted: stopping the VM" >&2; exit 130' INT
trap 'echo "$me: terminated: stopping the VM" >&2; exit 143' TERM

# pyenv's python3 is a shell-script shim that starts some 40 processes per call: ~10 s under
# TCG. Put the interpreter it resolves to (here, for this directory) first on the guest's
# PATH: the same python3, without the detour.
guest_path=$PATH
py=$(command -v python3 || true)
if [[ "$py" == */shims/python3 ]]; then
  real=$(python3 -c 'import sys; print(sys.executable)' 2>/dev/null || true)
  if [ -x "$real" ] && [[ "$real" != */shims/* ]]; then
    guest_path="$(dirname "$real"):$PATH"
  fi
fi

# What the guest needs, in the control directory (9p tag rigctl, /run/rig-vm inside).
while IFS= read -r -d '' kv; do
  case "${kv%%=*}" in
    PWD|OLDPWD|SHLVL|_|BASH_FUNC_*) ;;
    PATH) printf 'PATH=%s\0' "$guest_path" ;;
    *) printf '%s\0' "$kv" ;;
  esac
done < <(env -0) > "$ctl/env"
printf '%s\0' "$@" > "$ctl/args"
printf '%s\0' "$cwd" > "$ctl/cwd"
printf '%s\n' "${share_paths[@]}" > "$ctl/shares"
cp "$here/guest-exec.sh" "$ctl/guest-exec.sh"

# The guest's console (ttyS0) and the command's stdout/stderr (virtio-serial ports) reach us
# through FIFOs, so they stream while the command runs.
mkfifo "$ctl/console.fifo" "$ctl/stdout.fifo" "$ctl/stderr.fifo"
if [ "$verbose" = 1 ]; then
  tee "$ctl/console.log" < "$ctl/console.fifo" >&2 &
else
  cat < "$ctl/console.fifo" > "$ctl/console.log" &
fi
readers+=($!)
cat < "$ctl/stdout.fifo" &
readers+=($!)
cat < "$ctl/stderr.fifo" >&2 &
readers+=($!)

esc() { printf '%s' "${1//,/,,}"; }  # qemu option values: a comma is written ',,'
if [ "$(id -u)" -eq 0 ]; then sec=passthrough; else sec=none; fi
virtfs=(-virtfs "local,path=/,mount_tag=hostroot,security_model=$sec,readonly=on,multidevs=remap"
        -virtfs "local,path=$(esc "$ctl"),mount_tag=rigctl,security_model=$sec,multidevs=remap")
i=0
for p in "${share_paths[@]}"; do
  virtfs+=(-virtfs "local,path=$(esc "$p"),mount_tag=rigshare$i,security_model=$sec,multidevs=remap")
  i=$((i + 1))
done

append="console=ttyS0 panic=-1"
[ "$verbose" = 1 ] || append+=" quiet"

# -accel tcg: KVM hangs on this machine, and TCG works everywhere. -cpu max: the host's
# binaries may use SSE4/AVX2. -nodefaults -nic none: no VGA, no network, no option ROMs.
# stdin is /dev/null: CI has none, and qemu must not touch a terminal.
timeout -s TERM -k 10 "$timeout_s" \
  qemu-system-x86_64 -accel tcg -cpu max -smp "$smp" -m "$mem" \
    -nodefaults -no-user-config -display none -no-reboot -nic none \
    -kernel "$img/vmlinuz" -initrd "$img/initrd.img" -append "$append" \
    -serial "file:$ctl/console.fifo" \
    -device virtio-rng-pci \
    -device virtio-serial-pci \
    -chardev "file,id=rigout,path=$(esc "$ctl/stdout.fifo")" \
    -device virtserialport,chardev=rigout,name=rig.stdout \
    -chardev "file,id=rigerr,path=$(esc "$ctl/stderr.fifo")" \
    -device virtserialport,chardev=rigerr,name=rig.stderr \
    "${virtfs[@]}" \
    < /dev/null > "$ctl/qemu.log" 2>&1 &
qpid=$!
qrc=0
wait "$qpid" || qrc=$?
qpid=""

# If qemu died before opening a FIFO, its reader still waits in open(): a writer that comes
# and goes releases it (it then reads EOF). Then let the readers drain.
for f in console stdout stderr; do
  exec {fd}<> "$ctl/$f.fifo"
  exec {fd}>&-
done
for p in "${readers[@]}"; do wait "$p" 2>/dev/null || true; done
readers=()

console_tail() {
  if [ -s "$ctl/qemu.log" ]; then
    echo "$me: --- qemu's messages ---" >&2
    tail -n 20 "$ctl/qemu.log" >&2
  fi
  if [ "$verbose" != 1 ] && [ -s "$ctl/console.log" ]; then
    echo "$me: --- last lines of the guest console (all of it: --verbose) ---" >&2
    tail -n 30 "$ctl/console.log" | tr -d '\r' >&2
  fi
}

if ((qrc == 124)); then
  echo "$me: TIMEOUT: the VM did not finish within ${timeout_s}s (--timeout, RIG_VM_TIMEOUT); qemu was killed. Under TCG everything is slow: raise the timeout if the command just needs longer." >&2
  console_tail
  exit 124
fi
if [ -f "$ctl/status" ]; then
  rc=$(cat "$ctl/status")
  [[ "$rc" =~ ^[0-9]+$ ]] || fail "the VM wrote a status that is not a number: '$rc'"
  exit "$rc"
fi
if [ -f "$ctl/guest-error" ]; then
  echo "$me: FAILED inside the VM: $(cat "$ctl/guest-error")" >&2
else
  echo "$me: FAILED: qemu exited with status $qrc without reporting the command's exit status" >&2
fi
console_tail
exit 125
