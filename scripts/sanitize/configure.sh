# Sourced by scripts/sanitize.sh and scripts/fuzz.sh: configures the one clang build folder both use, with
# AddressSanitizer + UndefinedBehaviorSanitizer (every UB report fatal) and libFuzzer's coverage
# instrumentation (-fsanitize=fuzzer-no-link), tests and fuzz targets on. The libraries are compiled once
# for the fuzz targets and for the sanitized tests: the instrumentation only counts edges, so the tests and
# the executables they start run as without it (the ASan runtime brings the coverage hooks; libFuzzer is
# linked into the fuzz targets alone).
# usage: slict_configure_asan FOLDER     (SLICT_TEST_DIRS: build only these tests/ subfolders)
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
