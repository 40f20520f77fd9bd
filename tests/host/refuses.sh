#!/usr/bin/env bash
# A refusal, checked exactly: refuses.sh STATUS PATTERN OUT_DIR COMMAND... runs COMMAND and
# passes only if it exits with exactly STATUS (rig-plan's 2, "written, but breaks its limits",
# is not a refusal), its output matches PATTERN (ERE), OUT_DIR does not exist afterwards and
# nothing else appeared beside it (no partial or temporary file in OUT_DIR's parent).
set -uo pipefail
[ $# -ge 4 ] || { echo "usage: $0 STATUS PATTERN OUT_DIR COMMAND..." >&2; exit 2; }
expected=$1 pattern=$2 out=$3
shift 3
parent=$(dirname "$out")
rm -rf "$out"
mkdir -p "$parent"
before=$(ls -A "$parent")
output=$("$@" 2>&1)
status=$?
after=$(ls -A "$parent")
echo "$output"
fail=0
[ "$status" -eq "$expected" ] || { echo "FAIL: exit $status, expected exactly $expected"; fail=1; }
grep -qE -- "$pattern" <<<"$output" || { echo "FAIL: no output matching: $pattern"; fail=1; }
[ ! -e "$out" ] || { echo "FAIL: $out was written:"; ls -la "$out"; fail=1; }
[ "$before" = "$after" ] || {
  echo "FAIL: $parent changed:"; diff <(echo "$before") <(echo "$after"); fail=1; }
[ "$fail" -eq 0 ] && echo "ok: exit $status, nothing written"
exit "$fail"
