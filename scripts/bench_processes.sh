# Sourced by the scripts that start slict processes (bench_distributed.sh, bench_map_queries.sh, bench_fleet.sh,
# soak.sh): the processes they start in the background, killed when the script exits however it ends. Set
# `bench` (the script's name, for messages) before sourcing.
pids=()
bench_cleanup() {
  local p
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
}
trap bench_cleanup EXIT
trap 'exit 130' INT TERM
die() {
  echo "$bench: $*" >&2
  exit 1
}
# start_in DIR NAME BIN ARGS...: a process in the background, its log DIR/NAME.log; waits (30 s at most) for its
# "running on DDS domain" (or "slict_record: recording") line. Sets last_pid.
start_in() {
  local dir=$1 name=$2 bin=$3 i
  shift 3
  "$bin" "$@" >"$dir/$name.log" 2>&1 &
  last_pid=$!
  pids+=("$last_pid")
  for i in $(seq 300); do
    grep -q "running on DDS domain\|slict_record: recording" "$dir/$name.log" && return 0
    kill -0 "$last_pid" 2>/dev/null || die "$name exited: $(tail -3 "$dir/$name.log")"
    sleep 0.1
  done
  die "$name did not start within 30 s"
}
# stop PID [NAME] [BOUND_S]: SIGINT, then its exit with status 0 within BOUND_S (default 30 s).
stop() {
  local pid=$1 name=${2:-process $1} bound=${3:-30} i
  kill -INT "$pid"
  for i in $(seq $((bound * 10))); do
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.1
  done
  kill -0 "$pid" 2>/dev/null && die "$name did not stop within $bound s of SIGINT"
  wait "$pid" || die "$name exited with status $?"
}
