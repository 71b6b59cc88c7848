#!/usr/bin/env bash
# Soak: a long simulated sequence played through slict_odometry, slict_map_server and slict_loop_server (three
# processes, each with its keyframe store, acknowledgements on), sampling every process's resident memory
# (VmRSS from /proc/PID/status) into a CSV: seconds since the playback started, one column per process in MB,
# then the keyframes in the map server's store and the seconds of data played so far. At the end it prints each
# process's summary line, slict_play's lines, the first, middle and last samples, each process's CPU time per
# second of data (the CSV's last columns: CPU seconds so far), and the ATE of the odometry's
# published poses and of the map server's final keyframe poses against the simulator's ground truth.
# usage: scripts/soak.sh [BUILD_DIR] [OUT_DIR] [DURATION_S] [RATE] [DOMAIN] [PERIOD_S] [MAX_LEAD_S] [MAX_WALL_S]
#        defaults: build/, BUILD_DIR/soak/, 3600 s of data, played at 10x, DDS domain 9, a sample every 5 s,
#        at most 10 s of data ahead of the odometry, no wall-clock limit
# The sequence (slict_sim --scenario urban_loop --duration DURATION_S --seed 1, MCAP with zstd chunks: 2.3 MB per
# second of data, 8.6 GB for an hour) is made when missing. RATE is an upper bound: slict_play --max-lead keeps
# the playback at most MAX_LEAD_S seconds of data ahead of the newest pose the odometry published, so what the
# odometry holds unprocessed stays bounded and its memory is not the backlog's (BENCHMARK.md "Soak"). With
# MAX_WALL_S > 0 the playback stops (SIGINT) after that many wall seconds; the data played is in play.log.
# SOAK_SET: extra --set KEY=VALUE for every process; SOAK_ODOMETRY_PREFIX: a command the odometry runs under
# (e.g. "heaptrack -o build/soak/odometry"); SOAK_ODOMETRY_KILL=1: the odometry is SIGKILLed at the end instead
# of stopped, so that heaptrack's "leaked" lists what it held then (BENCHMARK.md "Soak: the odometry's heap").
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
out=${2:-$build/soak}
duration=${3:-3600}
rate=${4:-10}
domain=${5:-9}
period=${6:-5}
max_lead=${7:-10}
max_wall=${8:-0}
config=$here/config/sim.yaml
tools=$build/tools
mkdir -p "$out"
seq=$out/seq_${duration}.mcap

bench=soak
source "$here/scripts/bench_processes.sh"

rss_mb() { awk '/^VmRSS:/ {printf "%.1f", $2 / 1024}' "/proc/$1/status" 2>/dev/null || echo ""; }
ticks=$(getconf CLK_TCK)
cpu_s() { awk -v t="$ticks" '{printf "%.1f", ($14 + $15) / t}' "/proc/$1/stat" 2>/dev/null || echo ""; }
stored() { sqlite3 -readonly "$out/map.db" "SELECT count(*) FROM keyframes" 2>/dev/null || echo ""; }
data_s() { grep -o "[0-9.]* s of data" "$out/play.err" 2>/dev/null | tail -1 | cut -d' ' -f1 || echo ""; }

[ -f "$seq" ] || "$tools/sim/slict_sim" --quiet --scenario urban_loop --duration "$duration" --seed 1 --format mcap \
  --compression zstd --out "$seq" --gt "$out/seq_${duration}.gt.tum"
rm -f "$out"/map.db* "$out"/loop.db*
common=(--config "$config" --domain "$domain" --set delivery.keep_until_acknowledged=true)
for kv in ${SOAK_SET:-}; do common+=(--set "$kv"); done  # e.g. SOAK_SET="delivery.cached_clouds=20"
"$tools/nodes/slict_map_server" "${common[@]}" --store "$out/map.db" --snapshot-period 0 --out "$out/map" \
  > "$out/map.log" 2>&1 &
map=$!; pids+=("$map")
"$tools/nodes/slict_loop_server" "${common[@]}" --store "$out/loop.db" > "$out/loop.log" 2>&1 &
loop=$!; pids+=("$loop")
# shellcheck disable=SC2086  # the prefix is words
${SOAK_ODOMETRY_PREFIX:-} "$tools/nodes/slict_odometry" "${common[@]}" --sensor-qos playback --out "$out/odometry" \
  > "$out/odometry.log" 2>&1 &
odom=$!; odom_job=$odom; pids+=("$odom")
if [ -n "${SOAK_ODOMETRY_PREFIX:-}" ]; then  # the odometry is the prefix's child: its own pid for /proc
  for _ in $(seq 100); do
    child=$(pgrep -n -x slict_odometry || true)
    [ -n "$child" ] && odom=$child && pids+=("$odom") && break
    sleep 0.1
  done
fi
"$tools/play/slict_play" "$seq" --domain "$domain" --rate "$rate" --wait-for-subscribers 1 --max-lead "$max_lead" \
  --wait-timeout 300 > "$out/play.log" 2> "$out/play.err" &
play=$!; pids+=("$play")

csv=$out/rss.csv
echo "t_s,odometry_mb,map_server_mb,loop_server_mb,stored_keyframes,data_s,odometry_cpu_s,map_server_cpu_s,loop_server_cpu_s,play_cpu_s" > "$csv"
start=$(date +%s.%N)
elapsed() { awk -v s="$start" -v n="$(date +%s.%N)" 'BEGIN {printf "%.1f", n - s}'; }
play_cpu=""
sample() {
  local p; p=$(cpu_s "$play"); [ -n "$p" ] && play_cpu=$p
  echo "$(elapsed),$(rss_mb "$odom"),$(rss_mb "$map"),$(rss_mb "$loop"),$(stored),$(data_s),$(cpu_s "$odom"),$(cpu_s "$map"),$(cpu_s "$loop"),$play_cpu" >> "$csv"
}
while kill -0 "$play" 2>/dev/null; do
  sample
  if [ "$max_wall" != 0 ] && awk -v e="$(elapsed)" -v m="$max_wall" 'BEGIN {exit !(e >= m)}'; then
    kill -INT "$play" 2>/dev/null || true
    max_wall=0
  fi
  sleep "$period"
done
wait "$play" || { echo "soak: slict_play failed (see $out/play.log, $out/play.err)" >&2; exit 1; }
# The odometry works off what it holds (idle: under 5 % of a CPU over a period; its timers keep it above 0),
# for 600 s at most; then it stops (its last keyframes wait for their acknowledgements).
last=""
for _ in $(seq $((600 / period + 1))); do
  sample
  now=$(awk '{print $14 + $15}' "/proc/$odom/stat")
  [ -n "$last" ] && [ $((now - last)) -lt $((period * ticks / 20)) ] && break
  last=$now
  sleep "$period"
done
# CPU time (user + system, all threads) of each process over the run, per second of data played: two CPUs
# (this machine's) can play the data at most 2 / (their sum) times real time with every process keeping up.
cpu_line=$(tail -1 "$csv")
if [ "${SOAK_ODOMETRY_KILL:-0}" = 1 ]; then  # heaptrack's "leaked" then lists what the odometry held at the end
  kill -KILL "$odom"
else
  kill -INT "$odom"
fi
wait "$odom_job" || true
for p in "$loop" "$map"; do kill -INT "$p"; wait "$p" || true; done
pids=()
grep -h "^odometry (robot\|^map server:\|^loop server:" "$out/odometry.log" "$out/map.log" "$out/loop.log"
cat "$out/play.log"
n=$(($(wc -l < "$csv") - 1))
echo "samples (of $n): $(sed -n 2p "$csv") | $(sed -n "$((n / 2 + 1))p" "$csv") | $(tail -1 "$csv")"
echo "csv: $csv"
echo "$cpu_line" | awk -F, -v n="$(nproc)" '$6 > 0 {s = $7 + $8 + $9 + $10; printf "cpu s (per s of data): odometry %.1f (%.3f), map server %.1f (%.3f), loop server %.1f (%.3f), slict_play %.1f (%.3f); sum %.3f per s of data: at most %.1fx real time on %d CPUs\n", $7, $7 / $6, $8, $8 / $6, $9, $9 / $6, $10, $10 / $6, s / $6, n * $6 / s, n}'
# Accuracy over the run: the odometry's poses as it published them (each in the frame of its corrections so far),
# and the keyframe poses the map server ended with (every correction applied), against the simulator's truth.
for est in "$out/odometry/odometry.tum" "$out/map/keyframes.tum"; do
  [ -f "$est" ] && "$build/tools/eval/slict_eval" --est "$est" --ref "$out/seq_${duration}.gt.tum" 2>&1 | \
    sed "s|^|$(basename "$est"): |" | head -4
done
