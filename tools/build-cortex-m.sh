#!/usr/bin/env bash
# Builds the firmware for Cortex-M4F (arm-none-eabi-gcc, hard float, newlib-nano) with the
# project's warnings, which fail the build: the libraries and the STM32F405 image
# (.elf/.bin/.hex and a map file), then prints its size, RAM and stack report and checks it
# against the budgets (tools/firmware_budget.py). Usage: build-cortex-m.sh DIR
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$top/build/cortex-m}
cmake -S "$top" -B "$build" -G Ninja -DCMAKE_TOOLCHAIN_FILE="$top/cmake/arm-none-eabi.cmake" \
  -DCMAKE_BUILD_TYPE=MinSizeRel >/dev/null
cmake --build "$build"
python3 "$top/tools/firmware_budget.py" "$build"
