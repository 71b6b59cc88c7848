#!/usr/bin/env bash
# Distributed slict on the quick-start sequence (urban_loop, 60 s, seed 1; BENCHMARK.md "Distributed slict
# (DDS)"): slict_offline with loop closure as the reference, then over DDS on loopback
#   three   slict_map_server, slict_loop_server, slict_odometry as three processes, slict_play --rate 1
#   compr   the same with slict_odometry --compress-keyframes
#   cont    slict_container with the three components, slict_play --rate 1
#   odo     slict_odometry alone (no corrections), slict_play --rate 1
# and prints, for each: the ATE of the final keyframe poses (the map server's keyframes.tum; the odometry's
# odometry.tum for odo, against slict_offline's odometry.tum) against slict_offline's, the CPU seconds of each process (utime + stime from /proc/PID/stat
# just before SIGINT) and per second of data, the wall time from the first message played to the moment the
# processes stopped using CPU, the odometry's processing lag (that moment minus the end of the playback) and
# the keyframe cloud bytes the map server received (MB per minute of data).
# usage: scripts/bench_distributed.sh [BUILD_DIR] [OUT_DIR] [DOMAIN] [RUN ...]
#        defaults: build/, BUILD_DIR/bench_distributed/, DDS domain 200, all runs (three compr cont odo)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
out=${2:-$build/bench_distributed}
domain=${3:-200}
shift $(($# < 3 ? $# : 3))
runs=("$@")
[ ${#runs[@]} -gt 0 ] || runs=(three compr cont odo)
config=$here/config/sim.yaml
tools=$build/tools
tck=$(getconf CLK_TCK)
mkdir -p "$out"
seq=$out/seq.bag
gt=$out/seq.gt.tum

bench=bench_distributed
source "$here/scripts/bench_processes.sh"

# CPU seconds (utime + stime) of a live process.
cpu_ticks() { sed 's/^.*) //' "/proc/$1/stat" | awk '{ print $12 + $13 }'; }
ticks_to_s() { awk -v t="$1" -v hz="$tck" 'BEGIN { printf "%.2f", t / hz }'; }
now() { date +%s.%N; }
sub() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", a - b }'; }
div() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.3f", a / b }'; }
ate() { "$tools/eval/slict_eval" --est "$1" --ref "$gt" --json - --quiet | jq -r '.ate.translation_m.rmse * 1e4 | round / 1e4'; }

# start NAME DIR BIN ARGS...: in the background, log DIR/NAME.log (start_in, bench_processes.sh).
start() {
  local name=$1 dir=$2
  shift 2
  start_in "$dir" "$name" "$@"
}

# settle PID...: waits (at most 180 s) until none of the processes used more than one CPU tick in 3 s; prints
# the time of the last tick of the first process and of any of them.
settle() {
  local -a last=()
  local first_change all_change t i p c waited=0
  t=$(now)
  first_change=$t
  all_change=$t
  for p in "$@"; do last+=("$(cpu_ticks "$p")"); done
  while :; do
    sleep 0.2
    t=$(now)
    i=0
    for p in "$@"; do
      c=$(cpu_ticks "$p")
      # More than one tick in a sample is work, not an idle thread's wake-up.
      if [ $((c - last[i])) -gt 1 ]; then
        [ "$i" -eq 0 ] && first_change=$t
        all_change=$t
      fi
      last[i]=$c
      i=$((i + 1))
    done
    [ "$(awk -v a="$t" -v b="$all_change" 'BEGIN { print (a - b > 3) }')" = 1 ] && break
    waited=$((waited + 1))
    [ "$waited" -lt 900 ] || die "the processes did not settle within 180 s"
  done
  echo "$first_change $all_change"
}

# The quick-start sequence.
if [ ! -f "$seq" ] || [ ! -f "$gt" ]; then
  "$tools/sim/slict_sim" --scenario urban_loop --duration 60 --seed 1 --format bag --out "$seq" --gt "$gt" >/dev/null
fi
duration=$("$tools/data/slict_data" info "$seq" --json | jq -r '.duration_s')

echo "machine: $(nproc) vCPU, $(lscpu | sed -n 's/^Model name: *//p' | head -1); load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "sequence: $seq, $duration s of data; DDS domain $domain"
printf '| run | keyframe ATE (m) | offline ATE (m) | wall (s) | odometry lag (s) | CPU s: %s | CPU s per s of data: %s | keyframe clouds (MB/min) | load avg |\n' \
  "odometry / map / loop (or container)" "odometry / map / loop (or container)"
echo "|---|---:|---:|---:|---:|---:|---:|---:|---|"

# slict_offline with loop closure (kept from an earlier run of this script when its outputs are there).
offline_load="$(cut -d' ' -f1 /proc/loadavg)"
if [ -f "$out/offline/time.txt" ] && [ -f "$out/offline/keyframes.tum" ]; then
  offline_load="(earlier run)"
else
  mkdir -p "$out/offline"
  /usr/bin/time -f "%U %S %e" -o "$out/offline/time.txt" "$tools/offline/slict_offline" --config "$config" \
    --input "$seq" --out "$out/offline" >"$out/offline/offline.log" 2>&1 ||
    die "slict_offline failed: $(tail -3 "$out/offline/offline.log")"
fi
offline_ate=$(ate "$out/offline/keyframes.tum")
offline_odometry_ate=$(ate "$out/offline/odometry.tum")
read -r ou os oe <"$out/offline/time.txt"
ocpu=$(awk -v u="$ou" -v s="$os" 'BEGIN { printf "%.2f", u + s }')
printf '| slict_offline | %s | %s | %s | - | %s | %s | - | %s |\n' "$offline_ate" "$offline_ate" "$oe" "$ocpu" \
  "$(div "$ocpu" "$duration")" "$offline_load"

run() {
  local kind=$1 dir=$out/$1 rate=1
  rm -rf "$dir"
  mkdir -p "$dir"
  local -a names=() procs=() odo_args=(--sensor-qos playback)
  [ "$kind" = compr ] && odo_args+=(--compress-keyframes)
  local common=(--config "$config" --domain "$domain")
  case $kind in
    three | compr)
      start map "$dir" "$tools/nodes/slict_map_server" "${common[@]}" --out "$dir/map"
      names+=(map) && procs+=("$last_pid")
      start loop "$dir" "$tools/nodes/slict_loop_server" "${common[@]}" --out "$dir/loop"
      names+=(loop) && procs+=("$last_pid")
      start odometry "$dir" "$tools/nodes/slict_odometry" "${common[@]}" --out "$dir/odometry" "${odo_args[@]}"
      names=(odometry "${names[@]}") && procs=("$last_pid" "${procs[@]}")
      ;;
    cont)
      start container "$dir" "$tools/nodes/slict_container" "${common[@]}" --out "$dir/container" \
        --components odometry,map_server,loop_server --sensor-qos playback
      names+=(container) && procs+=("$last_pid")
      ;;
    odo)
      start odometry "$dir" "$tools/nodes/slict_odometry" "${common[@]}" --out "$dir/odometry" "${odo_args[@]}"
      names+=(odometry) && procs+=("$last_pid")
      ;;
  esac
  # Discovery among the processes (the keyframe readers must match the odometry's writer before its first keyframe).
  sleep 2
  local t0 t_end settled
  t0=$(now)
  timeout 600 "$tools/play/slict_play" "$seq" --domain "$domain" --rate "$rate" --wait-for-subscribers 1 \
    --wait-timeout 60 --quiet >"$dir/play.log" 2>&1 || die "slict_play failed: $(tail -3 "$dir/play.log")"
  t_end=$(now)
  settled=$(settle "${procs[@]}")
  local first_done=${settled% *} all_done=${settled#* }
  local -a cpus=()
  local i
  for i in "${!procs[@]}"; do cpus+=("$(ticks_to_s "$(cpu_ticks "${procs[$i]}")")"); done
  for i in "${!procs[@]}"; do stop "${procs[$i]}" "${names[$i]}"; done
  pids=()
  local kf mb="-" summary
  case $kind in
    cont) kf=$dir/container/keyframes.tum ;;
    odo) kf=$dir/odometry/odometry.tum ;;
    *) kf=$dir/map/keyframes.tum ;;
  esac
  [ -f "$kf" ] || die "no $kf"
  summary=$(cat "$dir"/*.log | grep -E '^(odometry \(robot|map server:|loop server)' || true)
  echo "$summary" >"$dir/summary.txt"
  local bytes
  bytes=$(echo "$summary" | sed -n 's/.*keyframe clouds \([0-9]*\) B as received.*/\1/p' | head -1)
  [ -n "$bytes" ] && mb=$(awk -v b="$bytes" -v d="$duration" 'BEGIN { printf "%.2f", b / 1e6 / (d / 60) }')
  local cpu_list per_list
  cpu_list=$(IFS=/ && echo "${cpus[*]}")
  cpu_list=${cpu_list//\// / }
  per_list=$(for c in "${cpus[@]}"; do div "$c" "$duration" && echo; done | paste -sd/ | sed 's#/# / #g')
  local ref=$offline_ate
  [ "$kind" = odo ] && ref="$offline_odometry_ate (odometry.tum)"
  printf '| %s | %s | %s | %s | %s | %s | %s | %s | %s |\n' "$kind (rate $rate)" "$(ate "$kf")" "$ref" \
    "$(sub "$all_done" "$t0")" "$(sub "$first_done" "$t_end")" "$cpu_list" "$per_list" "$mb" "$(cut -d' ' -f1 /proc/loadavg)"
}

for r in "${runs[@]}"; do
  case $r in
    three | compr | cont | odo) run "$r" ;;
    *) die "unknown run '$r' (three, compr, cont, odo)" ;;
  esac
done
echo "outputs and logs in $out"
