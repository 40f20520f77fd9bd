# Sourced by the end-to-end shell tests: check NAME EXPECTED_STATUS PATTERN COMMAND... runs
# COMMAND, and passes if it exits with EXPECTED_STATUS and its output matches PATTERN (ERE).
# Counts into $passes and $failures; finish_checks prints the tally and sets the exit status.
failures=0
passes=0

check() {
  local name=$1 expected=$2 pattern=$3
  shift 3
  local output status
  output=$("$@" 2>&1)
  status=$?
  if [ "$status" -ne "$expected" ] || ! grep -qE -- "$pattern" <<<"$output"; then
    echo "FAIL $name: exit $status (expected $expected), output:"
    echo "$output" | sed 's/^/    /'
    failures=$((failures + 1))
  else
    echo "ok   $name: $(grep -E -- "$pattern" <<<"$output" | head -n 1)"
    passes=$((passes + 1))
  fi
}

finish_checks() {
  echo "$passes passed, $failures failed"
  [ "$failures" -eq 0 ]
}
