#!/usr/bin/env bash
# rig-td end to end: info shows the version 2 fields; validate refuses a damaged block, and a
# plan whose samples break the limits its header claims (the runtime's own per-sample check,
# in rig-play's words), which info reports; validate's memory does not grow with the plan;
# csv -o writes whole or not at all and never onto its input.
# Usage: test_rig_td.sh BUILD_DIR
set -u
build=$1
td=$build/host/apps/rig-td
fixture=$build/host/apps/rig-fixture
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# shellcheck source=check.sh
. "$(dirname "$0")/check.sh"

"$fixture" "$work/plan.rtd" >/dev/null
cp "$work/plan.rtd" "$work/damaged.rtd"
# Byte 1000 is in samples 32 to 47 (block 2: 192 + 2 x (16 x 24 + 4) = 968 to 1355).
printf '\x55' | dd of="$work/damaged.rtd" bs=1 seek=1000 conv=notrunc status=none
cp "$work/plan.rtd" "$work/input.partial"
# One bit of the trailer (the file's last byte; 192 + 1701 x 24 + 107 x 4 + 4 = 41448 bytes).
cp "$work/plan.rtd" "$work/trailer.rtd"
last=$(od -An -tu1 -j 41447 -N1 "$work/plan.rtd" | tr -d ' ')
printf "\\x$(printf %02x $((last ^ 1)))" | dd of="$work/trailer.rtd" bs=1 seek=41447 conv=notrunc status=none
# A step of 0.05 rad in joint 1 from sample 700 on: every CRC right, the second difference at
# sample 700 about 50 000 rad/s^2. The same step passes under a claimed limit above it.
"$fixture" --step-at 700 "$work/step.rtd" >/dev/null
"$fixture" --step-at 1700 "$work/step_last.rtd" >/dev/null
"$fixture" --step-at 700 --accel-limit 60000 "$work/step_allowed.rtd" >/dev/null

check info_version 0 "^format version  2$" "$td" info "$work/plan.rtd"
check info_block_samples 0 "^block samples   16 \(107 blocks" "$td" info "$work/plan.rtd"
check info_stop_samples 0 "^stop samples    0 \(unknown\)$" "$td" info "$work/plan.rtd"
check validates 0 "valid: 1701 samples .*\(107 block CRCs" "$td" validate "$work/plan.rtd"
check validates_the_samples 0 "; every second difference within the plan's limits, at rest at both ends$" \
  "$td" validate "$work/plan.rtd"
check info_plan_check 0 "^plan check      ok: every second difference within the plan's limits" \
  "$td" info "$work/plan.rtd"
check refuses_a_step_in_the_plan 1 \
  "step.rtd: sample 700, joint 1: second difference beyond the acceleration limit: 5[0-9]{4}\.?[0-9]* rad/s\^2 against the plan's limit 11.8 rad/s\^2$" \
  "$td" validate "$work/step.rtd"
check refuses_a_step_at_the_last_sample 1 "sample 1700, joint 1: second difference beyond" \
  "$td" validate "$work/step_last.rtd"
check info_reports_the_step 0 \
  "^plan check      sample 700, joint 1: second difference beyond the acceleration limit: 5[0-9]{4}" \
  "$td" info "$work/step.rtd"
check holds_the_step_to_the_claimed_limit 0 "valid: 1701 samples" "$td" validate "$work/step_allowed.rtd"
check refuses_damaged_block 1 "byte 1352 \(block_crc of samples 32 to 47\): block CRC does not match" \
  "$td" validate "$work/damaged.rtd"
check refuses_damaged_trailer 1 "byte 41444 \(crc32\): file CRC does not match" \
  "$td" validate "$work/trailer.rtd"
check csv_to_file 0 "^1702 " bash -c "'$td' csv '$work/plan.rtd' -o '$work/plan.csv' && wc -l '$work/plan.csv'"
check csv_file_is_stdout 0 "^same$" bash -c "'$td' csv '$work/plan.rtd' | cmp - '$work/plan.csv' && echo same"
check csv_refuses_its_input 1 "refusing to write .*plan.rtd: it is the input file" \
  "$td" csv "$work/plan.rtd" -o "$work/plan.rtd"
check csv_input_untouched 0 "valid: 1701 samples" "$td" validate "$work/plan.rtd"
ln -s plan.rtd "$work/link.rtd"
check csv_refuses_its_input_by_link 1 "it is the input file" "$td" csv "$work/plan.rtd" -o "$work/link.rtd"
check csv_refuses_its_input_as_temporary 1 "its temporary .*input.partial is the input file" \
  "$td" csv "$work/input.partial" -o "$work/input"
check csv_of_damaged_file_writes_nothing 1 "block CRC does not match" \
  "$td" csv "$work/damaged.rtd" -o "$work/damaged.csv"
check csv_no_output_left 0 "^none$" bash -c "ls '$work'/damaged.csv* 2>/dev/null || echo none"
check csv_stdout_of_damaged_file_prints_nothing 0 "^0$" \
  bash -c "'$td' csv '$work/damaged.rtd' 2>/dev/null | wc -c"

# Validation streams (issue 13: it held every sample until the CRC was checked, 4.2 GB of
# RSS for a 4.3 GB file): its peak RSS on a 9.7 MB plan (400 s at 1 ms) is that on the 41 KB
# one. Measured (Debug, ASan, 9 runs): from 68 KB less to 64 KB more; holding the samples
# would add the file's 9.7 MB. The bound, 640 KB, is 10x the most measured.
"$fixture" --duration 400 "$work/long.rtd" >/dev/null
peak_kb() {
  python3 -c 'import resource, subprocess, sys
subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, check=True)
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)' "$@"
}
short_kb=$(peak_kb "$td" validate "$work/plan.rtd")
long_kb=$(peak_kb "$td" validate "$work/long.rtd")
check validate_in_constant_memory 0 "^grew -?[0-9]+ KB$" bash -c \
  "echo grew $((long_kb - short_kb)) KB; [ $((long_kb - short_kb)) -lt 640 ]"

finish_checks
