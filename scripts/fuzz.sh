#!/usr/bin/env bash
# Builds every libFuzzer target (tools/fuzz/fuzz_*.cpp) with clang, ASan and UBSan, and runs each for
# SECONDS seconds (default 600) on its seed corpus (tools/fuzz/corpus/<name>/, plus anything earlier
# runs found in build-fuzz/corpus/<name>/). Crashes land in build-fuzz/crashes/<name>/.
# usage: scripts/fuzz.sh [SECONDS] [TARGET ...]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-600}; shift || true
build=${SLICT_FUZZ_BUILD:-$here/build-fuzz}
CC=clang CXX=clang++ cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DSLICT_BUILD_FUZZERS=ON -DSLICT_BUILD_TESTS=OFF -DSLICT_BUILD_BENCHMARKS=OFF -DSLICT_WERROR=OFF \
  -DCMAKE_C_FLAGS="-fsanitize=address,undefined -fsanitize=fuzzer-no-link" \
  -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fsanitize=fuzzer-no-link" >/dev/null
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for f in "$here"/tools/fuzz/fuzz_*.cpp; do targets+=("$(basename "$f" .cpp)"); done
fi
cmake --build "$build" --target "${targets[@]}" -j"$(nproc)"
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t"; crashes="$build/crashes/$t"
  mkdir -p "$corpus" "$crashes"
  seeds=()
  [ -d "$here/tools/fuzz/corpus/$t" ] && seeds+=("$here/tools/fuzz/corpus/$t")
  echo "fuzz: $t for ${seconds}s"
  "$build/tools/fuzz/$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 \
    -artifact_prefix="$crashes/" -print_final_stats=1 "$corpus" "${seeds[@]}" 2>&1 | tail -n 12
done
