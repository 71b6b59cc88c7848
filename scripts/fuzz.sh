#!/usr/bin/env bash
# Builds the libFuzzer targets (tools/fuzz/fuzz_*.cpp) with clang, ASan and UBSan, and runs them one after
# the other. Each run resumes from its corpus: the seeds in tools/fuzz/corpus/<name>/ plus everything earlier
# runs kept in build-asan/corpus/<name>/ (new units are added there). Crashes land in build-asan/crashes/<name>/.
# The folder is scripts/sanitize.sh's (scripts/sanitize/configure.sh), so the libraries build once for both.
# Every run appends one line to build-asan/fuzz_runs.tsv: date, target, seconds run, runs, new units, peak RSS (MB),
# files in its crash folder afterwards, and the CPU seconds (user + sys) the fuzzer used (what a run under `nice`
# on a busy machine got; empty without /usr/bin/time).
# usage: scripts/fuzz.sh [SECONDS] [TARGET[:SECONDS] ...]
#   SECONDS: the time per target (default 600); TARGET:SECONDS gives one target its own time.
#   No target: every one. SLICT_FUZZ_JOBS: build jobs (default nproc); SLICT_FUZZ_BUILD: the folder;
#   SLICT_FUZZ_NO_BUILD=1: run the targets as built (while another build runs in the folder).
#   SLICT_FUZZ_TIMEOUT: the seconds one input may take before it counts as a finding (default 10). libFuzzer
#   measures it in wall time, so a fuzzer under `nice` beside a busier job on its CPU can report a timeout for an
#   input that takes milliseconds: rerun such a unit alone before taking it for a finding.
#   Run it under `nice` on a shared machine, best pinned to a CPU of its own (taskset -c N).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
seconds=600
timeout=${SLICT_FUZZ_TIMEOUT:-10}
[[ "$timeout" =~ ^[1-9][0-9]*$ ]] || { echo "fuzz.sh: SLICT_FUZZ_TIMEOUT='$timeout' is not a whole number of seconds >= 1" >&2; exit 2; }
if [ $# -gt 0 ] && [[ "$1" =~ ^[0-9]+$ ]]; then seconds=$1; shift; fi
build=${SLICT_FUZZ_BUILD:-$here/build-asan}
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$here}
if [ -z "${SLICT_FUZZ_NO_BUILD:-}" ]; then
  source "$here/scripts/sanitize/configure.sh"
  slict_configure_asan "$build"
fi
runs=("$@")
if [ ${#runs[@]} -eq 0 ]; then
  for f in "$here"/tools/fuzz/fuzz_*.cpp; do runs+=("$(basename "$f" .cpp)"); done
fi
targets=()
for r in "${runs[@]}"; do targets+=("${r%%:*}"); done
[ -n "${SLICT_FUZZ_NO_BUILD:-}" ] || cmake --build "$build" --target "${targets[@]}" -j"${SLICT_FUZZ_JOBS:-$(nproc)}"
for r in "${runs[@]}"; do
  t=${r%%:*}; s=$seconds
  [ "$r" != "$t" ] && s=${r#*:}
  corpus="$build/corpus/$t"; crashes="$build/crashes/$t"
  mkdir -p "$corpus" "$crashes"
  seeds=()
  [ -d "$here/tools/fuzz/corpus/$t" ] && seeds+=("$here/tools/fuzz/corpus/$t")
  echo "fuzz: $t for ${s}s"
  log="$build/fuzz_$t.log"
  started=$(date +%s)
  cpu="$build/fuzz_$t.cpu"; rm -f "$cpu"
  timer=()
  [ -x /usr/bin/time ] && timer=(/usr/bin/time -f "%U %S" -o "$cpu")
  "${timer[@]}" "$build/tools/fuzz/$t" -max_total_time="$s" -timeout="$timeout" -rss_limit_mb=4096 -malloc_limit_mb=2048 \
    -artifact_prefix="$crashes/" -print_final_stats=1 "$corpus" "${seeds[@]}" >"$log" 2>&1 || true
  tail -n 12 "$log"
  stat() { sed -n "s/^stat::$1: *//p" "$log" | tail -n 1; }
  # The seconds it ran (a crash or a signal ends a run before its time).
  cpu_s=
  [ -s "$cpu" ] && cpu_s=$(awk 'NF == 2 && $1 ~ /^[0-9.]+$/ { printf "%.0f", $1 + $2 }' "$cpu")
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$(date -u +%F)" "$t" "$(($(date +%s) - started))" "$(stat number_of_executed_units)" \
    "$(stat new_units_added)" "$(stat peak_rss_mb)" "$(ls "$crashes" | wc -l)" "$cpu_s" >>"$build/fuzz_runs.tsv"
done
