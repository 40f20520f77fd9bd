#!/usr/bin/env bash
# The whole test suite, from a fresh clone: installs what is missing, builds with ASan and
# UBSan, runs every ctest test (unit, closed-loop simulation, planner, Cortex-M build, vcan
# integration), and exits non-zero if anything fails.
set -euo pipefail
cd "$(dirname "$0")/.."

tools/setup-deps.sh
if [ -x tools/vm/setup.sh ]; then
  tools/vm/setup.sh
fi

build=${RIG_TEST_BUILD:-build/test}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Debug -DRIG_SANITIZE=ON >/dev/null
cmake --build "$build"
ctest --test-dir "$build" --output-on-failure -j2 "$@"
