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

. "$(dirname "$0")/../install-lib.sh"
install_debian_packages tools/vm/setup.sh "${apt_packages[@]}"
install_python_packages tools/vm/setup.sh "$(IFS=,; echo "${pip_imports[*]}")" "${pip_packages[@]}"
