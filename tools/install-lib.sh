# shellcheck shell=bash
# Sourced by tools/setup-deps.sh and tools/vm/setup.sh: installs what is missing, and prints
# nothing when everything is there.

# install_debian_packages WHO PACKAGE...: apt-get install of the packages not yet installed.
install_debian_packages() {
  local who=$1 pkg sudo=""
  shift
  local missing=()
  for pkg in "$@"; do
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed'; then
      missing+=("$pkg")
    fi
  done
  ((${#missing[@]})) || return 0
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "$who: installing Debian packages: ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  # Wait for another apt (unattended-upgrades, a second setup) instead of failing at once.
  local lock=(-o DPkg::Lock::Timeout=600)
  if ! $sudo apt-get "${lock[@]}" update -qq; then
    echo "$who: FAILED: apt-get update (is the Debian mirror reachable?)" >&2
    return 1
  fi
  # --no-install-recommends: qemu's recommends alone pull in a desktop's worth of packages.
  if ! $sudo apt-get "${lock[@]}" install -y -qq --no-install-recommends "${missing[@]}" >/dev/null; then
    echo "$who: FAILED: apt-get install ${missing[*]}" >&2
    return 1
  fi
}

# install_python_packages WHO "MODULE,..." REQUIREMENT...: pip install for the python3 on PATH
# unless every module already imports.
install_python_packages() {
  local who=$1 modules=$2
  shift 2
  if ! command -v python3 >/dev/null; then
    echo "$who: FAILED: no python3 on PATH" >&2
    return 1
  fi
  python3 -c "import $modules" 2>/dev/null && return 0
  echo "$who: installing Python packages for $(command -v python3): $*" >&2
  local flags=(-q --disable-pip-version-check --no-input --root-user-action=ignore)
  # A Debian-managed python3 (PEP 668) refuses pip installs; the tests need the packages in
  # exactly this interpreter (the VM runs the host's own python3), so override that there.
  if python3 -c 'import sys, sysconfig, os; sys.exit(0 if os.path.exists(os.path.join(sysconfig.get_path("stdlib"), "EXTERNALLY-MANAGED")) else 1)'; then
    flags+=(--break-system-packages)
  fi
  if ! python3 -m pip install "${flags[@]}" "$@"; then
    echo "$who: FAILED: python3 -m pip install $*" >&2
    return 1
  fi
}
