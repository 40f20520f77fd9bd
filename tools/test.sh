#!/usr/bin/env bash
# The whole test suite, from a fresh clone: installs what is missing, builds with ASan and
# UBSan, runs every ctest test (unit, closed-loop simulation, planner, Cortex-M build, vcan
# integration), and exits non-zero if anything fails.
#
# ctest shows a test's own output only when it ends, and only on failure. The long tests (the
# vcan and Comedi VM tests, the VM image build with its kernel download) therefore also write
# stage lines to $RIG_PROGRESS, which this script shows on the terminal as they come.
set -euo pipefail
cd "$(dirname "$0")/.."

tools/setup-deps.sh
if [ -x tools/vm/setup.sh ]; then
  tools/vm/setup.sh
fi

build=${RIG_TEST_BUILD:-build/test}
echo "test.sh: configuring and building $build (Debug, ASan + UBSan)"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Debug -DRIG_SANITIZE=ON --log-level=WARNING
cmake --build "$build"

export RIG_PROGRESS="$(cd "$build" && pwd)/progress.log"
: >"$RIG_PROGRESS"
tail -n +1 -F --pid=$$ "$RIG_PROGRESS" 2>/dev/null | sed -u 's/^/    progress: /' &
echo "test.sh: running ctest (long tests report their stages as 'progress:' lines)"
ctest --test-dir "$build" --output-on-failure -j2 "$@"
