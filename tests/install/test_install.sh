#!/usr/bin/env bash
# The installed rig, as a user or another project gets it (docs/dependencies.md, "Install and
# packaging"): `cmake --install` into a DESTDIR under the prefix /usr; every program, header,
# the package config, the docs, examples and EDS where they belong; the installed rig-plan
# plans the installed example and the installed rig-td validates it; a project of someone
# else's (tests/install/consumer) finds the package with find_package(rig), links its C
# libraries and reads that plan through them.
#
#   test_install.sh BUILD_DIR WORK_DIR "CONSUMER_C_FLAGS"
set -uo pipefail
build=$1 work=$2 consumer_flags=$3
here=$(cd "$(dirname "$0")" && pwd)
. "$here/../host/check.sh"

rm -rf "$work"
mkdir -p "$work"
dest=$work/destdir
usr=$dest/usr
check "cmake --install into DESTDIR" 0 '' env DESTDIR="$dest" cmake --install "$build" --prefix /usr

missing=""
for f in bin/rig-plan bin/rig-simulate bin/rig-play bin/rig-td bin/rig-fixture bin/rig-image \
         bin/rig-link bin/rig-drive-sim include/rig/rig_taught_data.h include/rig/rig_runtime.h \
         include/rig/rig_hal.h include/rig/rig_sim_hal.h include/rig/rig_can_hal.h \
         lib/librig_core.a lib/librig_taught_data.a lib/cmake/rig/rigConfig.cmake \
         lib/cmake/rig/rigConfigVersion.cmake lib/cmake/rig/rigTargets.cmake \
         share/rig/README.md share/rig/rig-drive-sim.eds share/rig/docs/task-file.md \
         share/rig/docs/images/fig9_accel_speed.png share/rig/examples/paper_task.toml \
         share/rig/examples/paper_device.toml; do
  [ -e "$usr/$f" ] || missing+=" $f"
done
check "every file in its place under /usr" 0 '^all there$' \
  sh -c "if [ -z '$missing' ]; then echo 'all there'; else echo 'missing:$missing'; exit 1; fi"

plan=$work/plan
check "installed rig-plan plans the installed example" 0 'total duration .* s, [0-9]+ samples' \
  "$usr/bin/rig-plan" "$usr/share/rig/examples/paper_task.toml" --out-dir "$plan"
check "installed rig-td validates that plan" 0 ': valid: [0-9]+ samples' "$usr/bin/rig-td" validate "$plan/plan.rtd"

# The consumer: configured against the DESTDIR only (no source or build tree of rig).
check "consumer: find_package(rig) configures" 0 'Build files have been written' \
  cmake -S "$here/consumer" -B "$work/consumer" -G Ninja -DCMAKE_PREFIX_PATH="$usr" \
    -DCMAKE_C_FLAGS="$consumer_flags" -DCMAKE_EXE_LINKER_FLAGS="$consumer_flags"
check "consumer: builds against the installed headers and libraries" 0 'Linking C executable' \
  cmake --build "$work/consumer"
check "consumer: uses no header from rig's source tree" 0 '^ok$' sh -c \
  "if grep -E '$(cd "$here/../.." && pwd)/(firmware|hal|host)/' '$work/consumer/build.ninja'; then exit 1; else echo ok; fi"
samples=$("$usr/bin/rig-td" info "$plan/plan.rtd" | sed -n 's/^samples *\([0-9]*\) .*/\1/p')
check "consumer: reads the plan through rig::rig_taught_data ($samples samples)" 0 \
  "^joints 3 samples ${samples:-unknown} complete first_u " "$work/consumer/rig_consumer" "$plan/plan.rtd"

finish_checks
