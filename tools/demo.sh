#!/usr/bin/env bash
# The main job. Plans the paper's test task with the proposed method and the conventional
# one, simulates both through the firmware's runtime on the paper's servos, prints a
# comparison table and a reproduction table beside the paper's numbers, and draws the figures.
# Everything goes to ${RIG_OUT:-out/demo}.
set -euo pipefail
cd "$(dirname "$0")/.."

tools/setup-deps.sh
build=${RIG_DEMO_BUILD:-build/release}
out=${RIG_OUT:-out/demo}
task=examples/paper_task.toml
device=examples/paper_device.toml
stage() { echo "demo: [$((SECONDS))s] $*"; }
# Every program (target rig-tools: rig-plan, rig-simulate, rig-play, rig-td, rig-fixture,
# rig-image, rig-link, rig-drive-sim), so the README's examples run from $build as well.
# Configure messages are kept to warnings; the compiler's output is shown as it comes.
stage "building every program in $build"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release --log-level=WARNING
cmake --build "$build" --target rig-tools
rm -rf "$out"
mkdir -p "$out/tasks"

# Variants of the paper task: the paper's reported radii, and the plan without the servo
# model (no [servo]: only the reference is kept within rho, docs/planner.md "The servo model").
sed 's/^rule = "tube".*/rule = "paper-reported"/' "$task" >"$out/tasks/reported_radii.toml"
sed '/^\[servo\]/,$d' "$task" >"$out/tasks/reference_only.toml"

plan() { # plan NAME TASK METHOD: rig-plan exits 2 for a plan that breaks its limits, which
         # is what the conventional method is expected to do
  local status=0
  "$build"/host/planner/rig-plan "$2" --method "$3" --out-dir "$out/plan/$1" >"$out/plan/$1.log" 2>&1 ||
    status=$?
  if [ "$status" -ne 0 ] && ! { [ "$3" = conventional ] && [ "$status" -eq 2 ]; }; then
    cat "$out/plan/$1.log"
    exit 1
  fi
}
simulate() { # simulate NAME PLAN TASK [OPTIONS]
  local name=$1 plan_dir=$2 task_file=$3
  shift 3
  local status=0
  "$build"/host/simulation/rig-simulate --task "$task_file" --plan "$out/plan/$plan_dir/plan.rtd" \
    --device "$device" --out-dir "$out/sim/$name" "$@" >/dev/null || status=$?
  [ "$status" -le 1 ] || { echo "demo: simulation $name refused its input"; exit 1; }
}

mkdir -p "$out/plan"
stage "planning the paper's task: proposed, conventional, the paper's radii, reference only"
plan paper "$task" paper
plan conventional "$task" conventional
plan reported_radii "$out/tasks/reported_radii.toml" paper
plan reference_only "$out/tasks/reference_only.toml" paper
"$build"/host/apps/rig-td validate "$out/plan/paper/plan.rtd"

stage "simulating the plans on the paper's servos (6 runs)"
simulate paper paper "$task"
simulate paper_no_compensator paper "$task" --compensator off
simulate paper_preview paper "$task" --compensator preview-inverse
simulate conventional conventional "$task" --accept-plan-limits
simulate reported_radii reported_radii "$out/tasks/reported_radii.toml"
simulate reference_only reference_only "$out/tasks/reference_only.toml"

stage "drawing the figures and the tables"
python3 tools/plot_figures.py --task "$task" --proposed-plan "$out/plan/paper" \
  --conventional-plan "$out/plan/conventional" --proposed-sim "$out/sim/paper" \
  --conventional-sim "$out/sim/conventional" --out "$out/figures"
python3 tools/demo_report.py "$out" | tee "$out/report.md"
echo "demo: plans in $out/plan, simulations in $out/sim, figures in $out/figures, tables in $out/report.md"
