#!/usr/bin/env bash
# Installs what rig needs on a fresh Debian 12 machine. Idempotent: when everything is
# already there it prints nothing and returns at once.
set -euo pipefail
. "$(dirname "$0")/install-lib.sh"

install_debian_packages setup-deps \
  build-essential cmake ninja-build pkg-config \
  libcmocka-dev \
  gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm \
  libeigen3-dev libtomlplusplus-dev libcli11-dev \
  libcomedi-dev libcomedi0
# (unit tests; the Cortex-M4F build and the emulator its image runs in; the host planner and
# tools; comedilib and its tools, comedi_config among them, for the DAQ back-end, docs/dac.md)

# The Debian package (cpack -G DEB, docs/dependencies.md): CPack finds the programs' shared
# libraries with dpkg-shlibdeps (dpkg-dev, from build-essential), and needs `file` for that.
install_debian_packages setup-deps file

# The fuzz targets (docs/fuzzing.md): clang and its compiler runtime (libFuzzer, the
# sanitizers) for the clang build the fuzz tests make (tools/build-fuzz.sh).
install_debian_packages setup-deps clang libclang-rt-14-dev

# python3 and pip: the test drivers (tests/firmware, tests/can) and the figures. A bare Debian
# has neither; where a python3 is already on PATH (pyenv, say), that one is used for the pip
# installs below and Debian's stays unused.
install_debian_packages setup-deps python3 python3-pip

# For the figures (tools/plot_figures.py).
install_python_packages setup-deps "matplotlib,numpy" "matplotlib>=3.7,<4"
