#!/usr/bin/env bash
# Two robots on one map over DDS on loopback (BENCHMARK.md "Several robots"): slict_sim --robots 2, then
# slict_map_server and slict_loop_server for robots 0 and 1, one slict_odometry per robot (robot 1's sensor
# topics under /robot1), one slict_play per robot at --rate 1, and slict_record recording what crosses the
# network between the robots and the servers. Prints the bytes per robot and topic, and per second of data
# (scripts/mcap_bytes_per_robot.py), and the servers' summary lines.
# usage: scripts/bench_fleet.sh [BUILD_DIR] [OUT_DIR] [DOMAIN] [DURATION_S] [compress]
#        defaults: build/, BUILD_DIR/bench_fleet/, DDS domain 201, 30 s of data; "compress" runs both odometries
#        with --compress-keyframes
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
out=${2:-$build/bench_fleet}
domain=${3:-201}
duration=${4:-30}
compress=()
[ "${5:-}" = compress ] && compress=(--compress-keyframes)
tools=$build/tools
config=$here/config/sim.yaml
mkdir -p "$out"

bench=bench_fleet
source "$here/scripts/bench_processes.sh"
# start NAME BIN ARGS...: in the background, log OUT/NAME.log (start_in, bench_processes.sh).
start() { start_in "$out" "$@"; }
# idle PID SECONDS: waits (at most 600 s) until the process used no more than one CPU tick per 0.5 s for SECONDS.
idle() {
  local pid=$1 quiet=$2 last now calm=0 i
  last=$(sed 's/^.*) //' "/proc/$pid/stat" | awk '{ print $12 + $13 }')
  for i in $(seq 1200); do
    sleep 0.5
    now=$(sed 's/^.*) //' "/proc/$pid/stat" | awk '{ print $12 + $13 }')
    if [ $((now - last)) -gt 1 ]; then calm=0; else calm=$((calm + 1)); fi
    last=$now
    [ $((calm * 5)) -ge $((quiet * 10)) ] && return 0
  done
  die "process $pid did not settle within 600 s"
}

echo "machine: $(nproc) vCPU, $(lscpu | sed -n 's/^Model name: *//p' | head -1); load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
"$tools/sim/slict_sim" --quiet --robots 2 --duration "$duration" --out "$out/sim"
start map "$tools/nodes/slict_map_server" --config "$config" --domain "$domain" --robots 0,1 --snapshot-period 0 --out "$out/map"
map_pid=$last_pid
start loop "$tools/nodes/slict_loop_server" --config "$config" --domain "$domain" --robots 0,1 --out "$out/loop"
loop_pid=$last_pid
start odometry0 "$tools/nodes/slict_odometry" --config "$config" --domain "$domain" --robot-id 0 --sensor-qos playback \
  "${compress[@]}"
odo0_pid=$last_pid
start odometry1 "$tools/nodes/slict_odometry" --config "$config" --domain "$domain" --robot-id 1 \
  --sensor-namespace /robot1 --sensor-qos playback "${compress[@]}"
odo1_pid=$last_pid
start record "$tools/record/slict_record" --out "$out/fleet.mcap" --domain "$domain" \
  --topics /slict/keyframes /slict/odometry /slict/path /tf /slict/corrected_poses
record_pid=$last_pid
sleep 2
"$tools/play/slict_play" "$out/sim/robot0/sequence.bag" --domain "$domain" --wait-for-subscribers 1 --quiet \
  >"$out/play0.log" 2>&1 &
play0=$!
pids+=("$play0")
"$tools/play/slict_play" "$out/sim/robot1/sequence.bag" --domain "$domain" --namespace /robot1 \
  --wait-for-subscribers 1 --quiet >"$out/play1.log" 2>&1 &
play1=$!
pids+=("$play1")
wait "$play0" || die "slict_play of robot 0 failed: $(tail -3 "$out/play0.log")"
wait "$play1" || die "slict_play of robot 1 failed: $(tail -3 "$out/play1.log")"
idle "$odo0_pid" 3
idle "$odo1_pid" 3
stop "$odo0_pid" odometry0 60
stop "$odo1_pid" odometry1 60
idle "$loop_pid" 10
stop "$loop_pid" loop 60
sleep 2
stop "$record_pid" record
stop "$map_pid" map
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
python3 "$here/scripts/mcap_bytes_per_robot.py" "$out/fleet.mcap" "$duration"
grep -h "^loop server:\|^map server:\|^odometry (robot" "$out"/*.log
