#!/usr/bin/env bash
# The serial link end to end: link_harness (the firmware's runtime on the simulated servos of
# the paper's device, in real time, served by the firmware's link server) driven by rig-link
# over a pty and over a unix socket. A corrupt plan is refused with its reason and never arms;
# the paper's plan uploads, arms, starts, holds, resumes and plays to DONE, and its telemetry
# is compared with rig-simulate's run of the same plan on the same device.
# Usage: test_link_e2e.sh BUILD_DIR SOURCE_DIR
set -u
build=$1
source=$2
link=$build/host/apps/rig-link
harness=$build/tests/link/link_harness
device=$source/examples/paper_device.toml
compare=$source/tests/link/compare_telemetry.py
work=$(mktemp -d)
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2>/dev/null; wait "$p" 2>/dev/null; done; rm -rf "$work"' EXIT
# shellcheck source=../host/check.sh
. "$source/tests/host/check.sh"

"$build/host/planner/rig-plan" "$source/examples/paper_task.toml" --out-dir "$work/paper" >/dev/null
plan=$work/paper/plan.rtd
"$build/host/simulation/rig-simulate" --task "$source/examples/paper_task.toml" --plan "$plan" \
  --device "$device" --out-dir "$work/sim" >/dev/null
samples=$("$build/host/apps/rig-td" validate "$plan" | sed -n 's/.*valid: \([0-9]*\) samples.*/\1/p')
cp "$plan" "$work/corrupt.rtd"
printf '\x55' | dd of="$work/corrupt.rtd" bs=1 seek=1000 conv=notrunc status=none

# start_harness NAME --pty FILE | --socket PATH: a fresh device, its joints at the plan's start.
start_harness() {
  local name=$1
  shift
  "$harness" --device "$device" --start-at "$plan" --store "$work/$name.partition" "$@" \
    >"$work/$name.log" 2>&1 &
  pids+=($!)
  for _ in $(seq 100); do
    [ -e "${@: -1}" ] && return 0
    sleep 0.05
  done
  echo "FAIL $name: the harness did not start"; cat "$work/$name.log"; exit 1
}

# The command's worth of one encoder count (the bound on the command, docs/serial-link.md):
# 2 pi / counts_per_rev x kp x volts_per_rad_s of the paper's device, and the command's own
# float32 rounding (the tick computes volts in float32, docs/runtime.md "Numbers"): two ulps
# at up to 8 V, 2 x 2^-21 V. Measured over the bound without it: 5.3e-8 V.
count_volts=$(python3 -c 'import math; print(2 * math.pi / 1048576 * 23.0 * 2.5 + 2 * 2.0 ** -21)')

start_harness pty --pty "$work/pty.name"
pty=$(cat "$work/pty.name")
check status_answers 0 "status: state IDLE, fault none, .*plan none" "$link" -p "$pty" status
check corrupt_plan_refused_before_sending 2 "refused, nothing sent: .*byte .*CRC does not match" \
  "$link" -p "$pty" upload "$work/corrupt.rtd"
check corrupt_plan_refused_by_the_device 1 "refused: plan invalid: byte [0-9]+: .*CRC does not match" \
  "$link" -p "$pty" upload --unchecked "$work/corrupt.rtd"
check corrupt_plan_never_arms 1 "arm refused: no valid plan committed" "$link" -p "$pty" arm
check corrupt_plan_left_idle 0 "state IDLE, .*plan invalid" "$link" -p "$pty" status
check start_without_arm_refused 1 "start refused: not allowed in this state \(state IDLE\)" \
  "$link" -p "$pty" start
check uploads_the_paper_plan 0 "plan valid \($samples samples" "$link" -p "$pty" upload "$plan"
# Garbage on the line (a fixed seed) with a valid plan ready: refused, and nothing moves.
python3 -c "import random; random.seed(7); open('$pty', 'wb').write(bytes(random.randrange(256) for _ in range(50000)))"
check garbage_never_arms 0 "status: state IDLE, fault none, samples played 0, plan valid" \
  "$link" -p "$pty" status
check plays_to_done 0 "until=DONE: state DONE, fault none, samples played $samples" \
  "$link" -p "$pty" run arm start until=DONE -t "$work/run.csv" --capture "$work/run.bytes"
# The same bytes, captured and decoded afterwards (as from QEMU's -serial file:): the same CSV.
# Ticks missing are records the device's ring dropped while this (shared, busy) host did not
# read the line; compare_telemetry.py places the rest by their tick numbers.
check decodes_a_capture 0 "decode: [0-9]+ telemetry records, [0-9]+ ticks missing, [0-9]+ other frames, 0 damaged" \
  "$link" decode "$work/run.bytes" -o "$work/decoded.csv"
check decoded_capture_is_the_live_telemetry 0 "^$" diff "$work/run.csv" "$work/decoded.csv"
check telemetry_has_every_tick 0 "telemetry: [0-9]+ records, 0 ticks missing" \
  "$link" -p "$pty" telemetry -o "$work/idle.csv" --seconds 0.2
check telemetry_matches_rig_simulate 0 "compared [0-9]+ ticks" \
  python3 "$compare" "$work/sim/simulation.csv" "$work/run.csv" --joints 3 --command-bound "$count_volts"
check reset_after_done 0 "reset: state IDLE" "$link" -p "$pty" reset

# A second device, over a unix socket: hold and resume along the way.
start_harness socket --socket "$work/device.sock"
sock=$work/device.sock
check uploads_over_a_socket 0 "plan valid \($samples samples" "$link" -p "$sock" upload "$plan"
check holds_resumes_and_plays_to_done 0 "until=DONE: state DONE, fault none, samples played $samples" \
  "$link" -p "$sock" run arm start wait=0.5 hold until=HOLDING wait=0.3 resume wait=0.2 \
  override=0.8 until=DONE -t "$work/hold.csv"
check held_on_the_way 0 "IDLE (ARMED )?RUNNING HOLDING RUNNING DONE" \
  bash -c "cut -d, -f2 '$work/hold.csv' | uniq | tr '\n' ' '"
# After override=0.8 the playback rate (column 6) settles at 0.8 plan samples per tick, to the
# float32 phase's rounding: the rate is x - phase, phase in [0, 2), so within 2 ulps of 2
# (4.8e-7). Measured: 0.7999999523 (4.8e-8 off).
check feed_override_took 0 "^settled at " bash -c "awk -F, '\$2 == \"RUNNING\" { r = \$6 }
  END { d = r - 0.8; if (d < 0) d = -d; print (r != \"\" && d <= 4.8e-7 ? \"settled at \" : \"off: \") r }' '$work/hold.csv'"
check matches_rig_simulate_until_the_hold 0 "compared [0-9]+ ticks" \
  python3 "$compare" "$work/sim/simulation.csv" "$work/hold.csv" --joints 3 \
  --command-bound "$count_volts" --until HOLDING

# A third device: stopped mid-plan, then reset at once. The device refuses a reset until its
# servo has settled on where the stop ended (docs/runtime.md, "Reset"); rig-link asks again
# until it is taken.
start_harness stopped --socket "$work/stopped.sock"
check reset_right_after_a_stop_is_taken_once_settled 0 "until=STOPPED: state STOPPED.*reset: state IDLE" \
  bash -c "'$link' -p '$work/stopped.sock' upload '$plan' >/dev/null &&
    '$link' -p '$work/stopped.sock' run arm start wait=0.5 stop until=STOPPED reset | tr '\n' ' '"
finish_checks
