#!/usr/bin/env bash
# The paper task end to end, as the demo runs it: plan (proposed, conventional, proposed
# without the servo model, proposed with a tracking reserve), simulate on the paper's device,
# check the figures the simulation reaches (check_paper_simulation.py), and draw the figures.
# Usage: test_paper_simulation.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
source=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
task=$source/examples/paper_task.toml
device=$source/examples/paper_device.toml
sed 's/^rule = "tube".*/rule = "tube"\ntracking_reserve = 0.001/' "$task" >"$work/reserve.toml"
sed '/^\[servo\]/,$d' "$task" >"$work/reference_only.toml"
grep -q '^\[servo\]' "$task" && ! grep -q '^\[servo\]' "$work/reference_only.toml" ||
  { echo "examples/paper_task.toml: no [servo] table to take out"; exit 1; }

plan() { # plan NAME TASK METHOD ALLOWED_STATUS
  local status=0
  "$build"/host/planner/rig-plan "$2" --method "$3" --out-dir "$work/plan/$1" >/dev/null || status=$?
  [ "$status" -eq "$4" ] || { echo "rig-plan $1: exit $status, expected $4"; exit 1; }
}
simulate() { # [SIM_DEVICE=FILE] simulate NAME PLAN TASK [OPTIONS]
  local name=$1 plan_name=$2 task_file=$3
  shift 3
  "$build"/host/simulation/rig-simulate --task "$task_file" --plan "$work/plan/$plan_name/plan.rtd" \
    --device "${SIM_DEVICE:-$device}" --out-dir "$work/sim/$name" "$@" >/dev/null
}

plan paper "$task" paper 0
plan conventional "$task" conventional 2
plan reserve "$work/reserve.toml" paper 0
plan reference_only "$work/reference_only.toml" paper 0
simulate paper paper "$task"
simulate paper_no_compensator paper "$task" --compensator off
simulate paper_preview paper "$task" --compensator preview-inverse
simulate conventional conventional "$task" --accept-plan-limits
simulate reserve reserve "$work/reserve.toml"
simulate reference_only reference_only "$work/reference_only.toml"
# The same plan on the CiA 402 drives in position mode (examples/cia402_device.toml).
SIM_DEVICE=$source/examples/cia402_device.toml simulate paper_position paper "$task"

# A device configured with the task's limits refuses the conventional plan.
status=0
"$build"/host/simulation/rig-simulate --task "$task" --plan "$work/plan/conventional/plan.rtd" \
  --device "$device" --out-dir "$work/sim/refused" >/dev/null 2>"$work/refused.txt" || status=$?
grep -q "plan honours .* device allows" "$work/refused.txt" && [ "$status" -eq 2 ] ||
  { echo "the conventional plan was not refused by the paper's device"; cat "$work/refused.txt"; exit 1; }

# Bad input is refused with what and where, and nothing is simulated.
refuse() { # refuse PATTERN ARGS...
  local pattern=$1 status=0
  shift
  "$build"/host/simulation/rig-simulate "$@" --out-dir "$work/sim/bad" >/dev/null 2>"$work/bad.txt" ||
    status=$?
  grep -qE -- "$pattern" "$work/bad.txt" && [ "$status" -eq 2 ] && [ ! -e "$work/sim/bad" ] ||
    { echo "rig-simulate $*: exit $status, expected 2 and '$pattern':"; cat "$work/bad.txt"; exit 1; }
}
head -c 1000 "$work/plan/paper/plan.rtd" >"$work/truncated.rtd"
refuse "truncated.rtd: byte 1000.*truncated" --task "$task" --plan "$work/truncated.rtd" --device "$device"
refuse "no-such-task.toml" --task "$work/no-such-task.toml" --plan "$work/plan/paper/plan.rtd" --device "$device"
refuse "paper_device.toml" --task "$device" --plan "$work/plan/paper/plan.rtd" --device "$device"

python3 "$source/tests/sim/check_paper_simulation.py" "$work"
python3 "$source/tools/plot_figures.py" --task "$task" --proposed-plan "$work/plan/paper" \
  --conventional-plan "$work/plan/conventional" --proposed-sim "$work/sim/paper" \
  --conventional-sim "$work/sim/conventional" --out "$work/figures" >/dev/null
python3 "$source/tests/sim/check_figures.py" "$work/figures" 1200 800 \
  fig6_control_input.png fig7_locus.png fig8_xyz_error.png fig9_accel_speed.png speed_profile.png
