#!/usr/bin/env bash
# Installs what rig needs on a fresh Debian 12 machine. Idempotent: when everything is
# already there it prints nothing and returns at once.
set -euo pipefail

apt_packages=(
  build-essential cmake ninja-build pkg-config
  libcmocka-dev                              # unit tests
  gcc-arm-none-eabi libnewlib-arm-none-eabi  # Cortex-M4F build
  libeigen3-dev libtomlplusplus-dev libcli11-dev  # host planner and tools
)

missing=()
for pkg in "${apt_packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$pkg")
  fi
done

if ((${#missing[@]})); then
  echo "setup-deps: installing ${missing[*]}" >&2
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# Python packages for the figures (tools/plot_figures.py), for the python3 on PATH.
python_packages=("matplotlib>=3.7,<4")
if ! python3 -c "import matplotlib, numpy" 2>/dev/null; then
  echo "setup-deps: installing ${python_packages[*]} with pip" >&2
  python3 -m pip install --quiet --disable-pip-version-check --root-user-action=ignore \
    "${python_packages[@]}"
fi
