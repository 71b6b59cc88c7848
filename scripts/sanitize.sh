#!/usr/bin/env bash
# Builds slict and its tests with AddressSanitizer + UndefinedBehaviorSanitizer (clang; LeakSanitizer on, so a
# leak fails the process that leaks it) in the folder scripts/fuzz.sh uses too (scripts/sanitize/configure.sh), and runs the unit and integration tests with ctest:
# the executables the multi-process tests start (slict_odometry, slict_map_server, ...) are the sanitized
# ones, so their leaks and UB count too. Any report stops the process with a non-zero status: the test fails.
# With --tsan it then builds the DDS tests with ThreadSanitizer in a second folder and runs the tests labelled
# dds (README.md, "Reliability", says what passes under TSan).
#
# usage: scripts/sanitize.sh [--tsan] [--only-tsan] [-R REGEX] [-L LABEL]
#   SLICT_SANITIZE_JOBS   build jobs (default: nproc)
#   SLICT_TEST_DIRS       build only these tests/ subfolders (a ;-list, as the CMake option)
#   SLICT_SANITIZE_TARGETS  build only these targets (a space-separated list; default: everything)
#   SLICT_ASAN_BUILD, SLICT_TSAN_BUILD   the folders (default: build-asan/, build-tsan/)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
asan=1; tsan=0; ctest_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --tsan) tsan=1 ;;
    --only-tsan) tsan=1; asan=0 ;;
    -R|-L|-E) ctest_args+=("$1" "$2"); shift ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) echo "sanitize.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
  shift
done
jobs=${SLICT_SANITIZE_JOBS:-$(nproc)}
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$here}
supp="$here/scripts/sanitize"

source "$here/scripts/sanitize/configure.sh"

status=0
if [ "$asan" = 1 ]; then
  build=${SLICT_ASAN_BUILD:-$here/build-asan}
  slict_configure_asan "$build"
  cmake --build "$build" -j"$jobs" ${SLICT_SANITIZE_TARGETS:+--target $SLICT_SANITIZE_TARGETS}
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:exitcode=86:detect_stack_use_after_return=1:check_initialization_order=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:exitcode=87"
  export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0:exitcode=88"
  # The multi-process tests' stop bounds are the normal build's; under ASan the odometry runs 6.7x slower
  # (README "Sanitizers"), so they are scaled (tests/dds/node_fixture.hpp, time_scale()).
  export SLICT_TEST_TIME_SCALE=7
  echo "sanitize.sh: ctest under ASan + UBSan + LSan in $build"
  (cd "$build" && ctest --output-on-failure --timeout 2700 "${ctest_args[@]}") || status=1
  unset ASAN_OPTIONS UBSAN_OPTIONS LSAN_OPTIONS SLICT_TEST_TIME_SCALE
fi
if [ "$tsan" = 1 ]; then
  build=${SLICT_TSAN_BUILD:-$here/build-tsan}
  slict_configure_tsan "$build"
  cmake --build "$build" -j"$jobs" ${SLICT_SANITIZE_TARGETS:+--target $SLICT_SANITIZE_TARGETS}
  export TSAN_OPTIONS="suppressions=$supp/tsan.supp:halt_on_error=1:exitcode=89:second_deadlock_stack=1"
  # TSan on one CPU: the stops measured 3-7x the normal build's bounds (README "Sanitizers").
  export SLICT_TEST_TIME_SCALE=10
  # On one CPU: oneTBB (uninstrumented) then runs every parallel_for on the calling thread, whose hand-offs TSan
  # cannot see (tsan.supp says why); DDS's and slict's own threads still interleave.
  one_cpu=()
  command -v taskset >/dev/null && one_cpu=(taskset -c 0)
  echo "sanitize.sh: ctest -L dds under TSan in $build${one_cpu:+ (one CPU)}"
  (cd "$build" && "${one_cpu[@]}" ctest --output-on-failure --timeout 2700 -L dds "${ctest_args[@]}") || status=1
fi
exit $status
