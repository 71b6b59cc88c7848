# Sourced by the scripts that start slict processes in the background: they add each one's id to `pids`;
# when the script exits, every one still running is killed (SIGKILL), and SIGINT or SIGTERM end the script
# through that exit.
pids=()
cleanup() {
  local p
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
}
trap cleanup EXIT
trap 'exit 130' INT TERM
