#!/usr/bin/env bash
# CPack's Debian package (docs/dependencies.md, "Install and packaging"): `cpack -G DEB` in
# the build directory makes rig_<version>_<arch>.deb, with the programs under /usr/bin, the
# package config under /usr/lib/cmake/rig, the examples under /usr/share/rig, and the shared
# libraries the programs need (found by dpkg-shlibdeps) in Depends.
#
#   test_package.sh BUILD_DIR WORK_DIR
set -uo pipefail
build=$1 work=$2
here=$(cd "$(dirname "$0")" && pwd)
. "$here/../host/check.sh"

rm -rf "$work"
mkdir -p "$work"
check "cpack -G DEB" 0 'package: .*\.deb generated' \
  cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work"
deb=$(ls "$work"/rig_*.deb 2>/dev/null | head -n 1)
check "dpkg-deb: a Debian package named rig" 0 '^ Package: rig$' dpkg-deb --info "${deb:-none}"
check "dpkg-deb: Depends names libcomedi0 and libstdc++6" 0 'libcomedi0.*libstdc\+\+6' \
  dpkg-deb --field "${deb:-none}" Depends
for f in ./usr/bin/rig-plan ./usr/bin/rig-drive-sim ./usr/lib/cmake/rig/rigConfig.cmake \
         ./usr/include/rig/rig_taught_data.h ./usr/share/rig/examples/paper_task.toml \
         ./usr/share/rig/rig-drive-sim.eds; do
  check "dpkg-deb: holds $f" 0 " $f\$" sh -c "dpkg-deb --contents '${deb:-none}' | awk '{print \" \" \$6}'"
done
finish_checks
