#!/usr/bin/env bash
# Builds the fuzz targets (docs/fuzzing.md): a clang build of the libraries and of
# tests/fuzz/fuzz_*.cpp with -fsanitize=fuzzer,address,undefined, in its own build folder
# (clang's libFuzzer cannot link into the gcc build). No clang is a failure, not a skip:
# tools/setup-deps.sh installs it. Usage: build-fuzz.sh DIR
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$top/build/fuzz}
for tool in clang clang++; do
  if ! command -v "$tool" >/dev/null; then
    echo "build-fuzz: FAILED: no $tool on PATH (tools/setup-deps.sh installs clang and libclang-rt-14-dev)" >&2
    exit 1
  fi
done
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
# -O1 -g and no NDEBUG: fast enough to fuzz, asserts kept, reports with lines.
cmake -S "$top" -B "$build" -G Ninja -DRIG_FUZZ=ON -DCMAKE_C_COMPILER=clang \
  -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  "${launcher[@]}" >/dev/null
cmake --build "$build" --target fuzz_targets
