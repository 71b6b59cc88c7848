# Sourced by scripts/sanitize.sh and scripts/fuzz.sh. slict_configure_asan configures the one clang build folder both use, with
# AddressSanitizer + UndefinedBehaviorSanitizer (every UB report fatal) and libFuzzer's coverage
# instrumentation (-fsanitize=fuzzer-no-link), tests and fuzz targets on. The libraries are compiled once
# for the fuzz targets and for the sanitized tests: the instrumentation only counts edges, so the tests and
# the executables they start run as without it (the ASan runtime brings the coverage hooks; libFuzzer is
# linked into the fuzz targets alone).
# slict_configure_tsan configures sanitize.sh's ThreadSanitizer folder (gcc; the tests of SLICT_TEST_DIRS, default
# the DDS ones).
# usage: slict_configure_asan FOLDER, slict_configure_tsan FOLDER   (SLICT_TEST_DIRS: build only these tests/ subfolders)

# FOLDER FLAGS [CMAKE ARGS...]: a RelWithDebInfo build with tests, compiled and linked with FLAGS. Warnings are not
# errors here: they change with sanitizer instrumentation (gcc's false -Wmaybe-uninitialized and -Warray-bounds);
# the normal build keeps -Werror.
slict_configure_sanitized() {
  local folder=$1 flags=$2
  shift 2
  cmake -S "$here" -B "$folder" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSLICT_BUILD_TESTS=ON \
    -DSLICT_BUILD_BENCHMARKS=OFF -DSLICT_WERROR=OFF "$@" \
    -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" \
    -DCMAKE_SHARED_LINKER_FLAGS="$flags" >/dev/null
}

slict_configure_asan() {
  local flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
  flags="$flags -fsanitize=fuzzer-no-link -fsanitize-ignorelist=$here/scripts/sanitize/ubsan_ignore.txt"
  CC=clang CXX=clang++ slict_configure_sanitized "$1" "$flags" -DSLICT_BUILD_FUZZERS=ON \
    ${SLICT_TEST_DIRS:+-DSLICT_TEST_DIRS="$SLICT_TEST_DIRS"}
}

slict_configure_tsan() {
  slict_configure_sanitized "$1" "-fsanitize=thread -fno-omit-frame-pointer" -DSLICT_TEST_DIRS="${SLICT_TEST_DIRS:-dds}"
}
