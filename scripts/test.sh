#!/usr/bin/env bash
# The test command (README quick start): installs what the build and tests need, builds everything
# with tests and benchmarks, and runs the whole test suite. Tests on ../shared/data run when it exists.
# usage: scripts/test.sh [BUILD_DIR]     (default: build/)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
jobs=${SLICT_JOBS:-$(nproc)}
# ccache hits across clones: paths below the checkout are hashed relative to it.
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$here}
bash "$here/scripts/setup.sh"
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSLICT_BUILD_TESTS=ON -DSLICT_BUILD_BENCHMARKS=ON
cmake --build "$build" -j"$jobs"
cd "$build"
ctest --output-on-failure -j"$jobs" --timeout 900
