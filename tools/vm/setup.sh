#!/usr/bin/env bash
# Installs what the vcan VM harness (tools/vm/) and the CAN integration tests need:
#  - Debian packages: qemu (TCG only), a static busybox for the initramfs, can-utils,
#    iproute2, kmod (modinfo, to order the kernel modules), cpio/gzip/xz/zstd to build
#    the initramfs and to unpack compressed modules;
#  - PyPI packages for the `python3` on PATH: python-can and canopen.
# Idempotent: when everything is there it prints nothing and returns at once.
set -euo pipefail

apt_packages=(
  qemu-system-x86   # qemu-system-x86_64, run with -accel tcg (KVM hangs on this machine)
  busybox-static    # /bin/busybox: the whole userland of the initramfs
  can-utils         # candump, cansend, ... (run from the host root inside the VM)
  iproute2          # ip link add ... type vcan
  kmod              # modinfo: module dependencies when building the initramfs
  cpio gzip         # initramfs archive
  xz-utils zstd     # modules may ship as .ko.xz or .ko.zst
)

# Versions are pinned to a major release: the tests are written against these APIs.
pip_packages=("python-can>=4.3,<5" "canopen>=2.3,<3")
pip_imports=(can canopen)

sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"

missing=()
for pkg in "${apt_packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$pkg")
  fi
done

if ((${#missing[@]})); then
  echo "tools/vm/setup.sh: installing Debian packages: ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  if ! $sudo apt-get update -qq; then
    echo "tools/vm/setup.sh: FAILED: apt-get update (is the Debian mirror reachable?)" >&2
    exit 1
  fi
  # --no-install-recommends: qemu's recommends pull in a desktop's worth of packages.
  if ! $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null; then
    echo "tools/vm/setup.sh: FAILED: apt-get install ${missing[*]}" >&2
    exit 1
  fi
fi

if ! command -v python3 >/dev/null; then
  echo "tools/vm/setup.sh: FAILED: no python3 on PATH (the CAN tests need one)" >&2
  exit 1
fi

if ! python3 -c "import $(IFS=,; echo "${pip_imports[*]}")" 2>/dev/null; then
  echo "tools/vm/setup.sh: installing Python packages for $(command -v python3): ${pip_packages[*]}" >&2
  pip_flags=(-q --disable-pip-version-check --no-input --root-user-action=ignore)
  # A Debian-managed python3 (PEP 668) refuses pip installs; the tests need the packages in
  # exactly this interpreter (the VM runs the host's own python3), so override that there.
  if python3 -c 'import sys, sysconfig, os; sys.exit(0 if os.path.exists(os.path.join(sysconfig.get_path("stdlib"), "EXTERNALLY-MANAGED")) else 1)'; then
    pip_flags+=(--break-system-packages)
  fi
  if ! python3 -m pip install "${pip_flags[@]}" "${pip_packages[@]}"; then
    echo "tools/vm/setup.sh: FAILED: python3 -m pip install ${pip_packages[*]}" >&2
    exit 1
  fi
fi
