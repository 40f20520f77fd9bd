#!/usr/bin/env bash
# Builds the runtime core and the simulated HAL for Cortex-M4F (arm-none-eabi-gcc, hard float,
# newlib-nano) with the project's warnings, which fail the build. Usage: build-cortex-m.sh DIR
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$top/build/cortex-m}
cmake -S "$top" -B "$build" -G Ninja -DCMAKE_TOOLCHAIN_FILE="$top/cmake/arm-none-eabi.cmake" \
  -DCMAKE_BUILD_TYPE=MinSizeRel >/dev/null
cmake --build "$build"
echo "Cortex-M4F libraries (text/data/bss, bytes):"
arm-none-eabi-size -t "$build"/firmware/*.a "$build"/hal/*.a "$build"/hal/socketcan/*.a | tail -n 1
