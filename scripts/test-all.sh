#!/bin/sh
# The whole test suite, as CI runs it on a fresh Debian 12 machine:
#   1. dependencies (only what is missing is installed);
#   2. the normal build with warnings as errors, and every ctest test
#      (Check unit tests, integration tests over real sockets, the Python
#      bindings with pymorse 1.4 and morsim.client, fuzz corpus replays);
#   3. Release and Debug builds with gcc and with clang, warnings as errors
#      (tests and benchmarks included), each running the unit tests;
#   4. the same suite under AddressSanitizer + UndefinedBehaviorSanitizer;
#   5. each libFuzzer target for a short bounded time;
#   6. the Debian packages: build, lintian, install, autopkgtests, remove.
# Warnings are errors here only: MORSIM_WERROR is off by default, so that a
# source build survives a newer compiler's new warnings.
# Set MORSIM_SKIP="compilers asan fuzz debs" to skip stages while developing.
set -eu
cd "$(dirname "$0")/.."
ROOT=$(pwd)
SKIP=${MORSIM_SKIP:-}
JOBS=$(nproc)
stage() { echo; echo "=== $* ==="; }
skipped() { case " $SKIP " in *" $1 "*) echo "(skipped: $1)"; return 0;; esac; return 1; }

stage "dependencies"
sh scripts/install-deps.sh
# The builds below take about 6 GB together; a full disk shows up late and
# as something else (Check's "Error in call to punpack": its result files
# cannot be written), so say how much there is at the start.
df -h . "${TMPDIR:-/tmp}" || true

stage "build and test"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMORSIM_WERROR=ON
cmake --build build -j "$JOBS"
(cd build && ctest --output-on-failure -j 2 --timeout 900)

if ! skipped compilers; then
  stage "Release and Debug, gcc and clang, warnings as errors"
  # Optimisation levels and compilers warn differently (gcc 12's
  # -Wformat-truncation appears only at -O3): build each, run its unit tests.
  for cc in gcc clang; do
    cxx=g++
    [ "$cc" = clang ] && cxx=clang++
    for type in Release Debug; do
      dir=build-$cc-$(echo "$type" | tr 'A-Z' 'a-z')
      cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE="$type" -DMORSIM_WERROR=ON \
        -DCMAKE_C_COMPILER="$cc" -DCMAKE_CXX_COMPILER="$cxx" >/dev/null
      cmake --build "$dir" -j "$JOBS"
      (cd "$dir" && ctest --output-on-failure -j 2 --timeout 300 -R '^unit\.')
      # Passed: its 1.3 GB is not needed again (set -e stops before this on
      # a failure, and the failed tree stays to look at).
      [ -n "${MORSIM_KEEP_BUILDS:-}" ] || rm -rf "$dir"
    done
  done
fi

if ! skipped asan; then
  stage "AddressSanitizer + UndefinedBehaviorSanitizer"
  # gcc: its sanitizer runtimes are shared libraries that libmorsim.so can
  # name, so the library links with --no-undefined as in the normal build.
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMORSIM_SANITIZE=ON \
    -DMORSIM_WERROR=ON -DMORSIM_BUILD_BENCH=OFF -DCMAKE_C_COMPILER=gcc -DCMAKE_CXX_COMPILER=g++
  cmake --build build-asan -j "$JOBS"
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  # Everything is several times slower here: the integration tests' waits
  # (deadlines, not what they measure) are three times as long
  # (tests/integration/conftest.py, MORSIM_TEST_SLOW).
  export MORSIM_TEST_SLOW="${MORSIM_TEST_SLOW:-3}"
  (cd build-asan && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
     ctest --output-on-failure -j 2 --timeout 1200 -E '^python\.')
  # The Python tests load the sanitized library into an uninstrumented
  # interpreter: the runtimes must be preloaded, and the interpreter's own
  # allocations are not ours to leak-check.
  SAN_RT="$(gcc -print-file-name=libasan.so):$(gcc -print-file-name=libubsan.so)"
  (cd build-asan && LD_PRELOAD="$SAN_RT" ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 \
     ctest --output-on-failure -j 2 --timeout 1200 -R '^python\.')
fi

if ! skipped fuzz && [ -x tests/fuzz/run_fuzzers.sh ]; then
  stage "fuzzing (short bounded runs)"
  # 24 s for each of the five targets: the 120 s the stage had with four.
  tests/fuzz/run_fuzzers.sh "${MORSIM_FUZZ_SECONDS:-24}"
fi

if ! skipped debs && [ -x tests/packaging/build_debs.sh ]; then
  stage "Debian packages"
  tests/packaging/build_debs.sh
fi

stage "all tests passed"
