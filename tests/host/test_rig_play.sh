#!/usr/bin/env bash
# rig-play end to end: a good plan plays to DONE (exit 0); bad or mismatched input is refused
# before motion (exit 2, with what and where); a start-position mismatch and a following-error
# fault end in FAULT (exit 1) with their reasons. Usage: test_rig_play.sh BUILD_DIR SOURCE_DIR
set -u
build=$1
source=$2
play=$build/host/apps/rig-play
fixture=$build/host/apps/rig-fixture
td=$build/host/apps/rig-td
device=$source/examples/paper_device.toml
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# shellcheck source=check.sh
. "$(dirname "$0")/check.sh"

"$fixture" "$work/plan.rtd" >/dev/null
"$fixture" --period 0.002 "$work/plan_2ms.rtd" >/dev/null
"$fixture" --robot-model other-arm "$work/other.rtd" >/dev/null
"$fixture" --start 0 0.6 --move 0.5 -0.3 "$work/two_joints.rtd" >/dev/null
"$fixture" --accel-limit 20 --duration 1.0 "$work/loose.rtd" >/dev/null
cp "$work/plan.rtd" "$work/corrupt.rtd"
printf '\x55' | dd of="$work/corrupt.rtd" bs=1 seek=1000 conv=notrunc status=none
head -c 2000 "$work/plan.rtd" >"$work/truncated.rtd"
"$fixture" --step-at 700 "$work/step.rtd" >/dev/null
sed 's/following_error_limit = 0.1/following_error_limit = 0.002/; s/start_tolerance = 0.005/start_tolerance = 0.001/' \
  "$device" >"$work/tight.toml"
sed 's/kp = 23.0/kp = -23.0/' "$device" >"$work/broken.toml"

check plays_to_done 0 "state DONE" "$play" "$work/plan.rtd" -d "$device" --fast -t "$work/t.csv"
ticks=$("$play" "$work/plan.rtd" -d "$device" --fast | sed -n 's/.* after \([0-9]*\) ticks.*/\1/p')
check telemetry_has_every_tick 0 "^$ticks$" bash -c "tail -n +2 '$work/t.csv' | wc -l"
check refuses_a_step_in_the_plan 2 "sample 700, joint 1: second difference beyond the acceleration limit: 5[0-9]{4}\.?[0-9]* rad/s\^2 against the plan's limit 11.8" \
  "$play" "$work/step.rtd" -d "$device" --fast
check refuses_to_overwrite_the_plan 2 "refusing to write .*plan.rtd: it is the input" "$play" "$work/plan.rtd" -d "$device" --fast -t "$work/plan.rtd"
check td_refuses_a_step_in_the_plan 1 "sample 700, joint 1: second difference" "$td" validate "$work/step.rtd"
check feed_override_plays_slower 0 "state DONE after ([3-9][0-9]{3}) ticks" "$play" "$work/plan.rtd" -d "$device" --fast --feed-override 0.5
check refuses_bad_feed_override 2 "feed-override: must be a finite number from 0 to 1, found 1.5" "$play" "$work/plan.rtd" -d "$device" --fast --feed-override 1.5
# A signal during the motion (real-time pacing): a controlled stop along the path, exit 3;
# Ctrl-Z's too (a suspended process would leave the servos holding its last command).
for signal in INT TERM HUP QUIT TSTP; do
  "$play" "$work/plan.rtd" -d "$device" -t "$work/sig.csv" >"$work/sig.out" 2>&1 &
  pid=$!
  sleep 0.6
  kill -s "$signal" "$pid"
  wait "$pid"
  status=$?
  check "sig${signal}_stops_on_the_path" 3 "state STOPPED" bash -c "cat '$work/sig.out'; exit $status"
  check "sig${signal}_was_a_controlled_stop" 0 "STOPPING" bash -c "[ $status -eq 3 ] && cut -d, -f3 '$work/sig.csv' | uniq"
done
# Telemetry into a pipe whose reader leaves early (SIGPIPE, ignored): the motion plays on to
# DONE and the telemetry is reported incomplete; a SIGPIPE sent is ignored too.
mkfifo "$work/tele.fifo"
check telemetry_into_a_closed_pipe_plays_on 0 "telemetry is incomplete.*state DONE after|state DONE after.*telemetry is incomplete" bash -c \
  "(head -c 300 '$work/tele.fifo' >/dev/null &); '$play' '$work/plan.rtd' -d '$device' --fast -t '$work/tele.fifo' 2>&1 | tr '\n' '|'; exit \${PIPESTATUS[0]}"
"$play" "$work/plan.rtd" -d "$device" >"$work/pipe.out" 2>&1 &
pid=$!
sleep 0.4
kill -s PIPE "$pid"
wait "$pid"
status=$?
check sigpipe_is_ignored 0 "state DONE" bash -c "cat '$work/pipe.out'; exit $status"
check refuses_corrupt_plan 2 "byte .*CRC does not match" "$play" "$work/corrupt.rtd" -d "$device" --fast
check refuses_truncated_plan 2 "byte 2000.*truncated" "$play" "$work/truncated.rtd" -d "$device" --fast
check refuses_other_period 2 "plan period 2000000 ns, device period 1000000 ns" "$play" "$work/plan_2ms.rtd" -d "$device" --fast
check refuses_other_robot 2 "robot model 'other-arm'" "$play" "$work/other.rtd" -d "$device" --fast
check refuses_other_joint_count 2 "plan has 2 joints, device 3" "$play" "$work/two_joints.rtd" -d "$device" --fast
check refuses_looser_limits 2 "joint 1: plan honours 20 rad/s\^2, device allows 11.8" "$play" "$work/loose.rtd" -d "$device" --fast
check refuses_bad_device_file 2 "broken.toml:[0-9]+:[0-9]+: .*'kp'" "$play" "$work/plan.rtd" -d "$work/broken.toml" --fast
check faults_on_start_position 1 "FAULT: plan/device mismatch \(start position\), joint 1" "$play" "$work/plan.rtd" -d "$device" --fast --sim-start-offset 0.01
check faults_on_following_error 1 "FAULT: following error, joint [0-9]" "$play" "$work/plan.rtd" -d "$work/tight.toml" --fast
check td_validates 0 "valid: 1701 samples" "$td" validate "$work/plan.rtd"
check td_rejects_corrupt 1 "CRC does not match" "$td" validate "$work/corrupt.rtd"
check td_exports_csv 0 "^t,q1,q2,q3$" bash -c "'$td' csv '$work/plan.rtd' | head -n 1"

finish_checks
