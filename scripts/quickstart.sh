#!/usr/bin/env bash
# The main job on the built-in default (README quick start): installs what slict needs, builds the tools,
# simulates the default sequence (urban_loop, 60 s, one 16-ring lidar at 10 Hz, a 200 Hz IMU) and runs
# slict_offline on it, printing the ATE against the simulator's ground truth and the real-time factor, then
# compares the final (loop-corrected) trajectory with the odometry as it was published, in one slict_eval plot.
# usage: scripts/quickstart.sh [BUILD_DIR] [OUT_DIR]     (defaults: build/, build/quickstart/)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
out=${2:-$build/quickstart}
jobs=${SLICT_JOBS:-$(nproc)}
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$here}
bash "$here/scripts/setup.sh"
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j"$jobs" --target slict_sim slict_offline slict_eval
mkdir -p "$out"
"$build/tools/sim/slict_sim" --scenario urban_loop --duration 60 --seed 1 --format bag \
  --out "$out/urban_loop.bag" --gt "$out/urban_loop.gt.tum" --calib "$out/urban_loop.calib.yaml"
"$build/tools/offline/slict_offline" --config "$here/config/sim.yaml" --input "$out/urban_loop.bag" \
  --gt "$out/urban_loop.gt.tum" --out "$out/run"
"$build/tools/eval/slict_eval" --ref "$out/urban_loop.gt.tum" --est "$out/run/trajectory.tum" \
  --est "$out/run/odometry.tum" --plot "$out/run/eval_compare.png" --quiet
echo "quickstart: outputs in $out/run (trajectory.tum, keyframes.tum, report.json, map_top.png, eval.png)"
echo "quickstart: the map: $out/run/map_top.png; final against live trajectory: $out/run/eval_compare.png"
