#!/usr/bin/env bash
# Map query latency (BENCHMARK.md "Map queries"): the quick-start sequence (urban_loop, 60 s, seed 1) through
# slict_play + slict_odometry into slict_map_server over DDS on loopback, twice:
#   pass 1  played at rate 2; the server's map is exported (map.slictmap) at the end, and slict_bench_map_query
#           times every query in process on it and writes the association point sets (1 000 and 10 000 points
#           near the surfaces)
#   pass 2  played at rate 1 while slict_map_client repeats, one after the other, a box query (20 m edge, every
#           depth, around the start), an association of the 1 000 and one of the 10 000 points, each --repeat
#           times: the latency over DDS while the server ingests keyframes, then once more when it is idle
# Pass 1 is skipped when OUT_DIR already holds its results.
# usage: scripts/bench_map_queries.sh [BUILD_DIR] [OUT_DIR] [DOMAIN] [REPEAT]
#        defaults: build/, BUILD_DIR/bench_map_queries/, DDS domain 229, 100
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
out=${2:-$build/bench_map_queries}
domain=${3:-229}
repeat=${4:-100}
config=$here/config/sim.yaml
tools=$build/tools
mkdir -p "$out"
seq=$out/seq.bag

bench=bench_map_queries
source "$here/scripts/bench_processes.sh"
# start NAME BIN ARGS...: in the background, log OUT/NAME.log (start_in, bench_processes.sh).
start() { start_in "$out" "$@"; }
client() { "$tools/nodes/slict_map_client" "$@" --domain "$domain" --timeout 60; }
# wait_caught_up: until the map server's keyframe count stops growing for 5 s.
wait_caught_up() {
  local last=-1 same=0 k
  while [ "$same" -lt 5 ]; do
    k=$(client stats --json | jq -r .keyframes)
    if [ "$k" = "$last" ]; then same=$((same + 1)); else same=0; last=$k; fi
    sleep 1
  done
  echo "$last"
}

[ -f "$seq" ] || "$tools/sim/slict_sim" --scenario urban_loop --duration 60 --seed 1 --format bag --out "$seq" \
  --gt "$out/seq.gt.tum" >/dev/null
echo "machine: $(nproc) vCPU, $(lscpu | sed -n 's/^Model name: *//p' | head -1); load average before: $(cut -d' ' -f1-3 /proc/loadavg)"

run_pass() {
  local rate=$1
  start map "$tools/nodes/slict_map_server" --config "$config" --domain "$domain" --snapshot-period 0
  map_pid=$last_pid
  start odometry "$tools/nodes/slict_odometry" --config "$config" --domain "$domain" --sensor-qos playback
  odo_pid=$last_pid
  "$tools/play/slict_play" "$seq" --domain "$domain" --rate "$rate" --wait-for-subscribers 1 --quiet &
  play_pid=$!
  pids+=("$play_pid")
}

if [ -f "$out/in_process.txt" ] && [ -f "$out/points_10000.txt" ]; then
  echo "pass 1: done before ($out/in_process.txt; delete it to run it again)"
  cat "$out/in_process.txt"
else
echo "pass 1: rate 2, then the exported map in process"
run_pass 2
wait "$play_pid"
echo "map server holds $(wait_caught_up) keyframes"
rm -rf "$out/map"
client export --dir "$out/map" --formats native >/dev/null
stop "$odo_pid"
stop "$map_pid"
"$build/tools/bench/slict_bench_map_query" --map "$out/map/map.slictmap" --write-points "$out" --runs "$repeat" \
  --box-edge 20 --box -10 -10 -10 10 10 10 | tee "$out/in_process.txt"
fi

echo "pass 2: rate 1, queries over DDS while the keyframes arrive"
run_pass 1
sleep 5  # the first keyframes are in
box=(--box -10 -10 -10 10 10 10)
while kill -0 "$play_pid" 2>/dev/null; do
  b=$(client query "${box[@]}" --repeat "$repeat" --json | jq -c '[.latency.p50_ms, .latency.p99_ms, .keyframes, (.surfels | length)]')
  a1=$(client associate --points "$out/points_1000.txt" --repeat "$repeat" --json | jq -c '[.latency.p50_ms, .latency.p99_ms, .keyframes]')
  a2=$(client associate --points "$out/points_10000.txt" --repeat "$repeat" --json | jq -c '[.latency.p50_ms, .latency.p99_ms, .keyframes]')
  echo "box [p50, p99 ms, keyframes at the end, surfels] $b   associate 1000 $a1   associate 10000 $a2" | tee -a "$out/over_dds.txt"
done
wait "$play_pid" || true
echo "after the playback (map still settling):"
b=$(client query "${box[@]}" --repeat "$repeat" --json | jq -c '[.latency.p50_ms, .latency.p99_ms, .keyframes, (.surfels | length)]')
echo "box idle-ish $b" | tee -a "$out/over_dds.txt"
wait_caught_up >/dev/null
b=$(client query "${box[@]}" --repeat "$repeat" --json | jq -c '[.latency.p50_ms, .latency.p99_ms, .keyframes, (.surfels | length)]')
a1=$(client associate --points "$out/points_1000.txt" --repeat "$repeat" --json | jq -c '[.latency.p50_ms, .latency.p99_ms, .keyframes]')
a2=$(client associate --points "$out/points_10000.txt" --repeat "$repeat" --json | jq -c '[.latency.p50_ms, .latency.p99_ms, .keyframes]')
echo "idle: box $b   associate 1000 $a1   associate 10000 $a2" | tee -a "$out/over_dds.txt"
stop "$odo_pid"
stop "$map_pid"
grep "map server:" "$out/map.log" || true
