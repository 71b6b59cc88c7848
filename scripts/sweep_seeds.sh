#!/usr/bin/env bash
# The odometry's seed sweep (BENCHMARK.md "Odometry: every seed"): slict_sim sequences of every scenario and
# seed, each run through slict_offline without loop closure three times: with the IMU noise densities of the
# simulator (matched), and with all four (gyro, accel, both bias random walks) 3x and 1/3 of them in the
# configuration. Prints one row per sequence: the SE(3) ATE of each run, the ratio of the mismatched runs to the
# matched one, the degenerate scans and the CPU per second of data; then the worst of each column.
# Sequences and runs already in OUT_DIR are reused (delete a run's folder to redo it). The 30 sequences take about
# 13 GB; each run keeps its trajectories, eval and report (its keyframe store is removed).
#
# usage: scripts/sweep_seeds.sh [options]
#   --build DIR        build folder [build]
#   --out DIR          where sequences and runs go [BUILD/sweep_seeds]
#   --config FILE      slict configuration [config/sim.yaml]
#   --scenarios LIST   comma-separated slict_sim scenarios [urban_loop,forest,aggressive]
#   --seeds A-B        seeds [1-10]
#   --duration S       seconds of data [120]
#   --noise LIST       comma-separated of matched, x3, x1/3 [matched,x3,x1/3]
#   --jobs N           runs at once [2]
#   --tag NAME         name of this configuration's runs (with --set: another name than the default) [default]
#   --set KEY=VALUE    passed to every slict_offline run (repeatable), e.g. --set map.association.keep=all
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=$here/build
out=
scenarios=urban_loop,forest,aggressive
seeds=1-10
duration=120
noises=matched,x3,x1/3
jobs=2
tag=default
config=$here/config/sim.yaml
sets=()
die() {
  echo "sweep_seeds: $*" >&2
  exit 2
}
while [[ $# -gt 0 ]]; do
  case $1 in
    --build) build=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --config) config=$2; shift 2 ;;
    --scenarios) scenarios=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --duration) duration=$2; shift 2 ;;
    --noise) noises=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --tag) tag=$2; shift 2 ;;
    --set) sets+=(--set "$2"); shift 2 ;;
    -h | --help) sed -n '2,20p' "$0"; exit 0 ;;
    *) die "unknown argument '$1' (--help lists them)" ;;
  esac
done
[[ $seeds =~ ^([0-9]+)-([0-9]+)$ ]] || die "--seeds expects A-B, got '$seeds'"
seed_list=$(seq "${BASH_REMATCH[1]}" "${BASH_REMATCH[2]}")
out=${out:-$build/sweep_seeds}
sim=$build/tools/sim/slict_sim
offline=$build/tools/offline/slict_offline
[[ -f $config ]] || die "no configuration $config"
for b in "$sim" "$offline"; do [[ -x $b ]] || die "$b is missing (cmake --build $build --target slict_sim slict_offline)"; done
command -v jq >/dev/null || die "jq is missing (scripts/setup.sh installs it)"
IFS=, read -r -a scenario_list <<<"$scenarios"
IFS=, read -r -a noise_list <<<"$noises"
mkdir -p "$out/seq" "$out/$tag"

# The configuration's IMU noise densities (config/sim.yaml = the simulator's), scaled by NOISE.
noise_sets() {
  local factor
  case $1 in
    matched) return 0 ;;
    x3) factor=3 ;;
    x1/3) factor=0.333333333333 ;;
    *) die "unknown noise '$1' (matched, x3, x1/3)" ;;
  esac
  local key value
  for key in gyro_noise accel_noise gyro_bias_random_walk accel_bias_random_walk; do
    value=$(grep -E "^ +$key:" "$config" | head -1 | awk '{print $2}')
    [[ -n $value ]] || die "no sensors.imu.$key in $config"
    printf -- '--set\nsensors.imu.%s=%s\n' "$key" "$(awk -v v="$value" -v f="$factor" 'BEGIN{printf "%.6g", v*f}')"
  done
}
noise_dir() { echo "${1//\//_}"; }

# One job: make the sequence if missing, then the run.
run_one() {
  local scenario=$1 seed=$2 noise=$3
  local name=${scenario}_s${seed}
  local bag=$out/seq/$name.bag dir=$out/$tag/$name.$(noise_dir "$noise")
  # A sequence counts when its marker and its bag are there (the bags may have been deleted to free the disk).
  if [[ ! -s $bag.done || ! -s $bag ]]; then
    # Several jobs may want the same sequence: the first one to take the lock makes it.
    (
      flock 9
      if [[ ! -s $bag.done || ! -s $bag ]]; then
        "$sim" --quiet --threads 1 --scenario "$scenario" --seed "$seed" --duration "$duration" --out "$bag" \
          --gt "$out/seq/$name.gt.tum" >"$out/seq/$name.log" 2>&1
        echo ok >"$bag.done"
      fi
    ) 9>"$bag.lock"
  fi
  [[ -s $dir/eval.json && -s $dir/report.json ]] && return 0
  local extra
  mapfile -t extra < <(noise_sets "$noise")
  rm -rf "$dir"
  if ! "$offline" --quiet --config "$config" --input "$bag" --gt "$out/seq/$name.gt.tum" --out "$dir" --no-loop \
    --no-map "${sets[@]}" "${extra[@]}" >"$dir.log" 2>&1; then
    echo "sweep_seeds: $name $noise failed (see $dir.log)" >&2
  fi
  # The keyframe store (every keyframe cloud, about 190 MB a run) is for slict_remap; the table needs none of it.
  rm -f "$dir"/keyframes.db "$dir"/keyframes.db-* "$dir"/keyframes.db.lock
}
export -f run_one noise_sets noise_dir die
export out tag duration sim offline config
SETS_JOINED=
[[ ${#sets[@]} -eq 0 ]] || SETS_JOINED=$(printf '%q ' "${sets[@]}")
export SETS_JOINED

jobs_list=()
# Every matched run first, so that a sweep cut short still has the complete first column.
for noise in "${noise_list[@]}"; do
  for scenario in "${scenario_list[@]}"; do
    for seed in $seed_list; do jobs_list+=("$scenario $seed $noise"); done
  done
done
printf '%s\n' "${jobs_list[@]}" |
  xargs -P "$jobs" -L 1 bash -c 'eval "sets=($SETS_JOINED)"; run_one "$@"' _

# The table.
ate() { [[ -s $1/eval.json ]] && jq -r '.ate.translation_m.rmse' "$1/eval.json" || echo nan; }
field() { [[ -s $1/report.json ]] && jq -r "$2" "$1/report.json" || echo nan; }
printf '%-12s %4s' scenario seed
for noise in "${noise_list[@]}"; do printf ' %10s' "ATE $noise"; done
for noise in "${noise_list[@]}"; do [[ $noise == matched ]] || printf ' %10s' "$noise/m"; done
printf ' %6s %7s\n' degen cpu/s
worst=()
for scenario in "${scenario_list[@]}"; do
  for seed in $seed_list; do
    name=${scenario}_s${seed}
    printf '%-12s %4d' "$scenario" "$seed"
    matched=nan
    col=0
    for noise in "${noise_list[@]}"; do
      a=$(ate "$out/$tag/$name.$(noise_dir "$noise")")
      [[ $noise == matched ]] && matched=$a
      printf ' %10.4f' "$a"
      worst[col]=$(awk -v a="$a" -v w="${worst[col]:-0}" 'BEGIN{print (a > w || a != a) ? a : w}')
      col=$((col + 1))
    done
    for noise in "${noise_list[@]}"; do
      [[ $noise == matched ]] && continue
      a=$(ate "$out/$tag/$name.$(noise_dir "$noise")")
      r=$(awk -v a="$a" -v m="$matched" 'BEGIN{printf "%.2f", (m > 0) ? a / m : 0/0}' 2>/dev/null || echo nan)
      printf ' %10s' "$r"
      worst[col]=$(awk -v a="$r" -v w="${worst[col]:-0}" 'BEGIN{print (a > w || a != a) ? a : w}')
      col=$((col + 1))
    done
    d=$(noise_dir "${noise_list[0]}")
    printf ' %6s %7.3f\n' "$(field "$out/$tag/$name.$d" .degenerate_scans)" \
      "$(field "$out/$tag/$name.$d" .cpu_real_time_factor)"
  done
done
printf '%-17s' "worst"
for i in "${!worst[@]}"; do
  if [[ $i -lt ${#noise_list[@]} ]]; then printf ' %10.4f' "${worst[i]}"; else printf ' %10s' "${worst[i]}"; fi
done
printf '\n'
