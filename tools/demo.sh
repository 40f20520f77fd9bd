#!/usr/bin/env bash
# The main job: builds rig, makes a plan, plays it through the runtime on the simulated servo
# plant with the paper's device file, and prints a summary. Output goes to ${RIG_OUT:-out/demo}.
set -euo pipefail
cd "$(dirname "$0")/.."

tools/setup-deps.sh
build=${RIG_DEMO_BUILD:-build/release}
out=${RIG_OUT:-out/demo}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" --target rig-fixture rig-play rig-td >/dev/null
mkdir -p "$out"

"$build"/host/apps/rig-fixture "$out/plan.rtd"
"$build"/host/apps/rig-td info "$out/plan.rtd"
"$build"/host/apps/rig-play "$out/plan.rtd" --device examples/paper_device.toml --fast \
  --telemetry "$out/telemetry.csv"
echo "demo: plan, telemetry and summary in $out/"
