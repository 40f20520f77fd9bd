#!/usr/bin/env bash
# Runs one fuzz target of a tools/build-fuzz.sh build for a bounded time (docs/fuzzing.md):
#   fuzz.sh BUILD NAME SECONDS [libFuzzer option...]
# The committed seeds (tests/fuzz/corpus/NAME) are read, never written; what the run finds is
# kept in BUILD/corpus/NAME, and a crashing input goes to BUILD/artifacts/NAME-crash-...
# Exit status: libFuzzer's (0: no crash, leak, sanitizer report or slow input in the run).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
build=$1 name=$2 seconds=$3
shift 3
binary=$build/tests/fuzz/fuzz_$name
if [ ! -x "$binary" ]; then
  echo "fuzz: FAILED: no $binary (build it with tools/build-fuzz.sh $build)" >&2
  exit 1
fi
mkdir -p "$build/corpus/$name" "$build/artifacts"
# -timeout: one input taking longer is a failure (a hang); the targets bound their work so
# that none should come near it (docs/fuzzing.md).
exec "$binary" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
  -print_final_stats=1 -artifact_prefix="$build/artifacts/$name-" "$@" \
  "$build/corpus/$name" "$top/tests/fuzz/corpus/$name"
