#!/usr/bin/env bash
# Builds (or finds in the cache) the kernel and initramfs of the rig vcan VM.
#
#   tools/vm/build-image.sh [--force]
#
# Prints the image directory (holding vmlinuz and initrd.img) on stdout; progress and errors
# go to stderr. The kernel is Debian's stock one: the package that linux-image-amd64 depends
# on, fetched with `apt-get download` and unpacked with `dpkg -x` (nothing is installed).
# The initramfs holds a static busybox, tools/vm/init and the kernel modules for virtio, 9p
# and CAN (with their dependencies, in load order).
#
# Cache: ${RIG_VM_CACHE:-$HOME/.cache/rig-vm}/<kernel package>_<version>_<hash>/, where the
# hash covers tools/vm/init, the module list, /bin/busybox and image_format (below). A
# directory is reused when its SHA256SUMS still match; after a successful build only the
# three newest are kept. The kernel .deb is kept in deb/ (current version only), so a change
# to init does not download it again.
#
# Environment: RIG_VM_CACHE (cache root), RIG_VM_KERNEL_PKG (kernel package to use instead of
# the one linux-image-amd64 depends on).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
cache=${RIG_VM_CACHE:-$HOME/.cache/rig-vm}
force=0
case "${1:-}" in
  --force) force=1 ;;
  "") ;;
  *) echo "usage: $0 [--force]" >&2; exit 2 ;;
esac

# Modules the guest needs; their dependencies are added from the modules' own metadata.
# virtio_pci: the PCI transport (pulls in virtio, virtio_ring and the legacy/modern helpers);
# 9pnet_virtio + 9p: the host's root and the shares; virtio_console: the command's
# stdout/stderr ports; virtio-rng: entropy, so getrandom() does not stall under TCG;
# can_raw, can_bcm (python-can's periodic sends), can_isotp, can_gw, vcan; comedi and
# comedi_test (the DAQ back-end's tests, docs/dac.md).
wanted_modules=(virtio_pci 9pnet_virtio 9p virtio_console virtio_rng
                can can_raw can_bcm can_isotp can_gw vcan comedi comedi_test)
# Parameters given to insmod. comedi: four unconfigured legacy devices, /dev/comedi0..3, for
# comedi_config to attach a driver to; comedi_test: no device of its own (it would take
# the next minor), only what comedi_config attaches.
declare -A module_params=([comedi]="comedi_num_legacy_minors=4" [comedi_test]="noauto=1")

step="start"
wait_for() {  # wait_for PID SECONDS: 0 once PID has exited, 1 if still running after SECONDS
  local i
  for ((i = 0; i < $2 * 10; i++)); do
    kill -0 "$1" 2>/dev/null || return 0
    sleep 0.1
  done
  ! kill -0 "$1" 2>/dev/null
}
die() {
  echo "build-image: FAILED at step '$step': $*" >&2
  exit 1
}
info() {  # to stderr, and to $RIG_PROGRESS when set (tools/test.sh shows it on the terminal)
  echo "build-image: $*" >&2
  if [ -n "${RIG_PROGRESS:-}" ]; then echo "build-image: $*" >>"$RIG_PROGRESS" || true; fi
}

for tool in apt-cache apt-get dpkg-deb modinfo cpio gzip sha256sum flock; do
  command -v "$tool" >/dev/null || die "'$tool' not found. Run tools/vm/setup.sh first."
done
[ -x /bin/busybox ] && file_is_static=$(LC_ALL=C ldd /bin/busybox 2>&1 || true)
[ -x /bin/busybox ] || die "/bin/busybox not found. Run tools/vm/setup.sh (package busybox-static)."
case "${file_is_static:-}" in
  *"not a dynamic executable"*|*"statically linked"*) ;;
  *) die "/bin/busybox is dynamically linked; the initramfs needs busybox-static (tools/vm/setup.sh installs it)." ;;
esac

mkdir -p "$cache" || die "cannot create the cache directory $cache (set RIG_VM_CACHE to a writable place)"
# One build at a time per cache; concurrent run.sh calls wait here.
exec 9>"$cache/.lock"
flock 9

# --- Which kernel ------------------------------------------------------------------------
step="resolve kernel package"
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"

# Sets kpkg and kver. apt-cache takes ~1 s here (no pkgcache.bin), so the answer is
# remembered in $cache/.resolved, keyed on the state of apt's package lists.
resolve_kernel() {
  local lists_state line
  lists_state=$( (stat -c '%n %s %Y' /var/lib/apt/lists/*Packages* 2>/dev/null || true;
                  echo "${RIG_VM_KERNEL_PKG:-}") | sha256sum | cut -c1-16)
  if [ -f "$cache/.resolved" ] && read -r line kpkg kver < "$cache/.resolved" &&
     [ "$line" = "$lists_state" ] && [ -n "$kpkg" ] && [ -n "$kver" ]; then
    return 0
  fi
  if [ -n "${RIG_VM_KERNEL_PKG:-}" ]; then
    kpkg=$RIG_VM_KERNEL_PKG
    kver=$(apt-cache show --no-all-versions "$kpkg" 2>/dev/null | sed -n 's/^Version: //p' | head -n1)
  else
    # "Depends: linux-image-6.1.0-58-amd64 (= 6.1.194-1)"
    line=$(apt-cache show --no-all-versions linux-image-amd64 2>/dev/null |
           sed -n 's/^Depends: \(linux-image-[0-9][^ ,]*\) (= \([^)]*\)).*/\1 \2/p' | head -n1)
    kpkg=${line%% *}
    kver=${line#* }
  fi
  [ -n "$kpkg" ] && [ -n "$kver" ] && [ "$kpkg" != "$kver" ] || return 1
  echo "$lists_state $kpkg $kver" > "$cache/.resolved"
}

# What the image is built from, besides the kernel: the init script, the module list, the
# busybox binary, and image_format, to be raised when this script changes what it builds.
image_format=2
inputs_hash=$( { cat "$here/init" /bin/busybox; echo "modules=${wanted_modules[*]} format=$image_format";
                 for m in "${!module_params[@]}"; do echo "$m ${module_params[$m]}"; done | LC_ALL=C sort; } |
              sha256sum | cut -c1-12) || die "cannot read $here/init or /bin/busybox"

is_valid() {  # is_valid DIR: a complete image whose files still match their checksums
  [ -f "$1/SHA256SUMS" ] && [ -s "$1/vmlinuz" ] && [ -s "$1/initrd.img" ] &&
    (cd "$1" && sha256sum --quiet --check SHA256SUMS >/dev/null 2>&1)
}

if ! resolve_kernel; then
  # No package lists yet (fresh machine) or stale ones: refresh once.
  info "apt does not know ${RIG_VM_KERNEL_PKG:-linux-image-amd64} (yet?): running apt-get update"
  $sudo apt-get update -qq >&2 || true
  if ! resolve_kernel; then
    # Offline: any cached image built from the same init and script still does the job.
    for d in "$cache"/*_"$inputs_hash"; do
      if [ "$force" = 0 ] && is_valid "$d"; then
        info "WARNING: cannot ask apt for the current kernel package; using the cached $(basename "$d")"
        echo "$d"
        exit 0
      fi
    done
    die "apt cannot resolve the kernel package (linux-image-amd64's dependency${RIG_VM_KERNEL_PKG:+, or RIG_VM_KERNEL_PKG=$RIG_VM_KERNEL_PKG}). Check 'apt-cache depends linux-image-amd64' and the Debian mirror, then retry."
  fi
fi

key="${kpkg}_${kver}_${inputs_hash}"
out="$cache/$key"
if [ "$force" = 0 ] && is_valid "$out"; then
  echo "$out"
  exit 0
fi
if [ -e "$out" ] && [ "$force" = 0 ]; then info "cached image $out is incomplete or damaged: rebuilding"; fi

# --- Build in a scratch directory, move into place at the end -----------------------------
work=$(mktemp -d "$cache/.build.XXXXXX") || die "cannot create a scratch directory in $cache"
trap 'rm -rf "$work"' EXIT

# The .deb is kept in $cache/deb/ (one version), so that a change to init costs no download.
step="download $kpkg=$kver"
deb="$cache/deb/${kpkg}_${kver}_amd64.deb"
if ! dpkg-deb --info "$deb" >/dev/null 2>&1; then
  size=$(apt-cache show --no-all-versions "$kpkg=$kver" 2>/dev/null | sed -n 's/^Size: //p' | head -n1)
  mb() { echo "$(( ${1:-0} / 1000000 ))"; }
  info "downloading $kpkg $kver ($(mb "$size") MB, once)"
  rm -rf "$cache/deb"
  mkdir -p "$work/dl" "$cache/deb"
  # As root, apt would try to drop to the _apt user, who cannot write here: don't. apt shows
  # no progress without a terminal, so the bytes received are reported every 10 s.
  (cd "$work/dl" && exec apt-get download -q=2 -o APT::Sandbox::User=root "$kpkg=$kver" >&2) &
  download=$!
  while ! wait_for "$download" 10; do
    got=$(du -sb "$work/dl" 2>/dev/null | cut -f1)
    info "downloading $kpkg: $(mb "$got") of $(mb "$size") MB"
  done
  wait "$download" ||
    die "apt-get download $kpkg=$kver failed. Is the Debian mirror reachable? Try 'apt-get update' and rerun."
  info "downloaded $kpkg $kver"
  got=$(ls "$work"/dl/*.deb 2>/dev/null | head -n1)
  [ -n "$got" ] || die "apt-get download left no .deb in $work/dl"
  mv "$got" "$deb" || die "cannot move $got to $deb"
fi

step="unpack $(basename "$deb")"
dpkg-deb -x "$deb" "$work/pkg" || die "dpkg-deb -x $deb failed (disk full? corrupt download? delete $deb and retry)"
krel=$(ls "$work/pkg/lib/modules" 2>/dev/null | head -n1)
[ -n "$krel" ] || die "no lib/modules/<release> in $kpkg"
moddir="$work/pkg/lib/modules/$krel"
[ -f "$work/pkg/boot/vmlinuz-$krel" ] || die "no boot/vmlinuz-$krel in $kpkg"

# --- Modules: find files, resolve dependencies, decompress --------------------------------
step="resolve kernel modules"
declare -A modfile=()   # normalised name (dashes -> underscores) -> path
while IFS= read -r f; do
  b=$(basename "$f")
  b=${b%.ko*}
  modfile[${b//-/_}]=$f
done < <(find "$moddir/kernel" -name '*.ko' -o -name '*.ko.xz' -o -name '*.ko.zst' -o -name '*.ko.gz')

mkdir -p "$work/root/lib/modules" "$work/root/bin"

# Decompress (insmod of busybox takes plain .ko only) into the initramfs tree.
unpack_module() {  # unpack_module NAME
  local src=${modfile[$1]} dst="$work/root/lib/modules/$1.ko"
  case "$src" in
    *.ko) cp "$src" "$dst" ;;
    *.ko.xz) command -v xz >/dev/null || die "$src is xz-compressed and xz is missing (tools/vm/setup.sh)"
             xz -dc "$src" > "$dst" ;;
    *.ko.zst) command -v zstd >/dev/null || die "$src is zstd-compressed and zstd is missing (tools/vm/setup.sh)"
              zstd -qdc "$src" > "$dst" ;;
    *.ko.gz) gzip -dc "$src" > "$dst" ;;
  esac || die "cannot decompress $src"
}

builtin_list="$moddir/modules.builtin"
is_builtin() { [ -f "$builtin_list" ] && sed 's#.*/##; s#\.ko$##; s#-#_#g' "$builtin_list" | grep -qx "$1"; }

declare -A state=()  # name -> visiting | done
order=()
visit() {  # depth-first: dependencies first
  local m=${1//-/_} deps d
  case "${state[$m]:-}" in
    done) return ;;
    visiting) die "module dependency cycle at $m" ;;
  esac
  if [ -z "${modfile[$m]:-}" ]; then
    if is_builtin "$m"; then state[$m]="done"; return; fi
    die "module $m is neither in $kpkg's lib/modules/$krel/kernel nor built in. Adjust wanted_modules in $here/build-image.sh."
  fi
  state[$m]=visiting
  unpack_module "$m"
  deps=$(modinfo -F depends "$work/root/lib/modules/$m.ko") || die "modinfo $m.ko failed"
  for d in ${deps//,/ }; do visit "$d"; done
  state[$m]="done"
  order+=("$m")
}
for m in "${wanted_modules[@]}"; do visit "$m"; done
for m in "${order[@]}"; do
  echo "$m ${module_params[$m]:-}"
done > "$work/root/lib/modules/load-order"

# --- initramfs ----------------------------------------------------------------------------
step="build initramfs"
cp /bin/busybox "$work/root/bin/busybox" || die "cannot copy /bin/busybox"
install -m 0755 "$here/init" "$work/root/init" || die "cannot copy $here/init"
mkdir -p "$work/image"
(cd "$work/root" && find . -mindepth 1 | LC_ALL=C sort | cpio -o -H newc -R 0:0 --quiet | gzip -9n) \
  > "$work/image/initrd.img" || die "cpio/gzip of the initramfs failed"
cp "$work/pkg/boot/vmlinuz-$krel" "$work/image/vmlinuz" || die "cannot copy vmlinuz-$krel"
cp "$work/pkg/boot/config-$krel" "$work/image/config" 2>/dev/null || true

{
  echo "kernel_package=$kpkg"
  echo "kernel_package_version=$kver"
  echo "kernel_release=$krel"
  echo "inputs_hash=$inputs_hash"
  echo "modules=${order[*]}"
  echo "built=$(date -u +%Y-%m-%dT%H:%M:%SZ)"
} > "$work/image/info"
(cd "$work/image" && sha256sum vmlinuz initrd.img info > SHA256SUMS) || die "sha256sum failed"

step="install into cache"
rm -rf "$out"
mv "$work/image" "$out" || die "cannot move the image to $out"
# Drop older images (other kernel versions, older init scripts), but keep the two previous
# ones: a run.sh started just before this build may still be about to boot one.
ls -1dt "$cache"/linux-image-*/ 2>/dev/null | tail -n +4 | while IFS= read -r d; do
  rm -rf "$d"
done
info "built $out (kernel $krel, $(du -h "$out/initrd.img" | cut -f1) initramfs)"
echo "$out"
