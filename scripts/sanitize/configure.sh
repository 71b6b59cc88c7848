# Sourced by scripts/sanitize.sh and scripts/fuzz.sh. slict_configure_asan configures the one clang build folder both use, with
# AddressSanitizer + UndefinedBehaviorSanitizer (every UB report fatal) and libFuzzer's coverage
# instrumentation (-fsanitize=fuzzer-no-link), tests and fuzz targets on. The libraries are compiled once
# for the fuzz targets and for the sanitized tests: the instrumentation only counts edges, so the tests and
# the executables they start run as without it (the ASan runtime brings the coverage hooks; libFuzzer is
# linked into the fuzz targets alone).
# slict_configure_tsan configures sanitize.sh's ThreadSanitizer folder (gcc; the tests of SLICT_TEST_DIRS, default
# the DDS ones).
# usage: slict_configure_asan FOLDER, slict_configure_tsan FOLDER   (SLICT_TEST_DIRS: build only these tests/ subfolders)
slict_configure_asan() {
  local flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
  flags="$flags -fsanitize=fuzzer-no-link -fsanitize-ignorelist=$here/scripts/sanitize/ubsan_ignore.txt"
  # Warnings are not errors here: they change with sanitizer instrumentation; the normal build keeps -Werror.
  CC=clang CXX=clang++ cmake -S "$here" -B "$1" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DSLICT_BUILD_TESTS=ON -DSLICT_BUILD_FUZZERS=ON -DSLICT_BUILD_BENCHMARKS=OFF -DSLICT_WERROR=OFF \
    ${SLICT_TEST_DIRS:+-DSLICT_TEST_DIRS="$SLICT_TEST_DIRS"} \
    -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" \
    -DCMAKE_SHARED_LINKER_FLAGS="$flags" >/dev/null
}

slict_configure_tsan() {
  local flags="-fsanitize=thread -fno-omit-frame-pointer"
  local dirs=${SLICT_TEST_DIRS:-dds}
  # Warnings are not errors here: gcc's warnings change with sanitizer instrumentation (false -Wmaybe-uninitialized
  # and -Warray-bounds); the normal build keeps -Werror.
  cmake -S "$here" -B "$1" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSLICT_BUILD_TESTS=ON \
    -DSLICT_BUILD_BENCHMARKS=OFF -DSLICT_WERROR=OFF -DSLICT_TEST_DIRS="$dirs" \
    -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" \
    -DCMAKE_SHARED_LINKER_FLAGS="$flags" >/dev/null
}
