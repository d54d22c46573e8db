#!/bin/sh
# Builds the libFuzzer targets with clang (-fsanitize=fuzzer,address,undefined)
# and runs each one for SECONDS (default 30), one after the other, at nice 19.
# Fails (exit 1) on any crash, leak, timeout, out-of-memory or sanitizer
# report; prints one summary line per target (executions, coverage, corpus).
#
#   tests/fuzz/run_fuzzers.sh [SECONDS] [TARGET...]
#
# TARGET: request, params, stream, scene, fleet, cluster (default: all six).
#
# Environment:
#   MORSIM_FUZZ_BUILD   build directory (default <repo>/build-fuzz)
#   MORSIM_FUZZ_JOBS    ninja -j (default 2)
#   MORSIM_FUZZ_ARGS    extra libFuzzer flags (e.g. -seed=1)
#   MORSIM_FUZZ_KEEP_GOING=1
#                       fork mode with -ignore_crashes: run the whole time
#                       and collect every finding instead of stopping at the
#                       first (the script still fails if there was any)
#
# Inputs found go to $MORSIM_FUZZ_BUILD/fuzz-corpus/<target>/ (the committed
# seeds in tests/fuzz/corpus/<target>/ are read, never written); crash
# inputs go to $MORSIM_FUZZ_BUILD/fuzz-artifacts/<target>/. Copy a crash
# input into tests/fuzz/corpus/<target>/ to make it a regression test that
# ctest replays (fuzz.replay.<target>).
#
# Nothing listens on any port but the service port of each world, bound to
# 127.0.0.1 on port 0 (see fuzz_common.h); fuzz_cluster's DDS participant
# is on loopback only, without multicast or peers (its own CYCLONEDDS_URI).
set -eu

SECONDS_EACH=${1:-30}
[ $# -gt 0 ] && shift
TARGETS=${*:-request params stream scene fleet cluster}

HERE=$(cd "$(dirname "$0")" && pwd)
REPO=$(cd "$HERE/../.." && pwd)
BUILD=${MORSIM_FUZZ_BUILD:-$REPO/build-fuzz}
JOBS=${MORSIM_FUZZ_JOBS:-2}
EXTRA=${MORSIM_FUZZ_ARGS:-}
KEEP_GOING=${MORSIM_FUZZ_KEEP_GOING:-0}

case $SECONDS_EACH in
  ''|*[!0-9]*) echo "run_fuzzers.sh: SECONDS must be a whole number" >&2; exit 2 ;;
esac

if [ ! -f "$BUILD/build.ninja" ] || ! grep -q '^MORSIM_FUZZ:BOOL=ON' "$BUILD/CMakeCache.txt" 2>/dev/null; then
  cmake -S "$REPO" -B "$BUILD" -G Ninja -DMORSIM_FUZZ=ON -DMORSIM_SANITIZE=ON \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DMORSIM_BUILD_BENCH=OFF >/dev/null
fi
bins=""
for t in $TARGETS; do bins="$bins fuzz_$t"; done
# shellcheck disable=SC2086
nice -n 19 ninja -C "$BUILD" -j"$JOBS" $bins >/dev/null

max_len() {
  case $1 in
    request|stream|fleet|cluster) echo 8192 ;;
    params) echo 4096 ;;
    scene) echo 16384 ;;
    *) echo 4096 ;;
  esac
}

status=0
summary=""
for t in $TARGETS; do
  bin=$BUILD/tests/fuzz/fuzz_$t
  seeds=$HERE/corpus/$t
  work=$BUILD/fuzz-corpus/$t
  art=$BUILD/fuzz-artifacts/$t
  log=$BUILD/fuzz-$t.log
  mkdir -p "$work" "$art"
  before=$(ls "$art" | wc -l)
  mode="-max_total_time=$SECONDS_EACH"
  if [ "$KEEP_GOING" = 1 ]; then
    mode="$mode -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1"
  fi
  echo "fuzz_$t: ${SECONDS_EACH}s (log: $log)"
  rc=0
  # The seed directory comes second: libFuzzer reads it but writes new
  # inputs only to the first.
  # shellcheck disable=SC2086
  ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=1} \
  UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1} \
    nice -n 19 "$bin" $mode -timeout=10 -rss_limit_mb=2048 -max_len="$(max_len "$t")" \
      -dict="$HERE/morsim.dict" -artifact_prefix="$art/" -print_final_stats=1 $EXTRA \
      "$work" "$seeds" >"$log" 2>&1 || rc=$?
  after=$(ls "$art" | wc -l)
  execs=$(grep -Eo '^stat::number_of_executed_units: *[0-9]+' "$log" | grep -Eo '[0-9]+$' | tail -1 || true)
  [ -n "$execs" ] || execs=$(grep -Eo '^#[0-9]+' "$log" | tail -1 | tr -d '#' || true)
  cov=$(grep -Eo 'cov: [0-9]+' "$log" | tail -1 || true)
  line="fuzz_$t: ${SECONDS_EACH}s, ${execs:-?} executions, ${cov:-cov: ?}, corpus $(ls "$work" | wc -l) files"
  if [ "$rc" -ne 0 ] || [ "$after" -gt "$before" ] || grep -qE 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:|ODE INTERNAL ERROR' "$log"; then
    line="$line: FINDINGS (exit $rc, $((after - before)) new artifact(s) in $art)"
    status=1
  else
    line="$line: no finding"
  fi
  echo "$line"
  summary="$summary$line
"
done
printf '\n%s' "$summary"
exit $status
