#!/usr/bin/env bash
# Fuzzes every parser for ILSLAM_FUZZ_RUNS inputs each (default 1000000) and prints the executions and the time
# per target (the figures of docs/reliability.md). Needs the fuzz targets: scripts/check.sh builds them into
# build-asan (or: cmake -B build-asan -DCMAKE_CXX_COMPILER=clang++-14 -DILSLAM_BUILD_FUZZERS=ON && cmake --build
# build-asan --target ilslam_fuzzers). The corpora grow in build-asan/fuzz_corpus/NAME (kept between runs);
# crashes land in build-asan/fuzz_crashes/NAME/ and make the script fail.
#   bench/fuzz.sh [TARGET...]     ILSLAM_FUZZ_RUNS=N  ILSLAM_FUZZ_JOBS=1 (parallel targets)  ILSLAM_FUZZ_BUILD=build-asan
set -uo pipefail
cd "$(dirname "$0")/.."
BUILD=${ILSLAM_FUZZ_BUILD:-build-asan}
RUNS=${ILSLAM_FUZZ_RUNS:-1000000}
TARGETS=("$@")
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=(tum_list associations trajectory detections settings meta_json map_file)
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
failed=0
printf '%-22s %10s %8s %10s %s\n' target inputs seconds inputs/s result
for t in "${TARGETS[@]}"; do
  bin="$BUILD/bin/fuzz_$t"
  [ -x "$bin" ] || { echo "error: $bin not built (see the header of $0)" >&2; exit 1; }
  corpus="$BUILD/fuzz_corpus/$t"
  crashes="$BUILD/fuzz_crashes/$t"
  log="$BUILD/fuzz_$t.log"
  mkdir -p "$corpus" "$crashes"
  t0=$(date +%s.%N)
  if "$bin" "$corpus" "fuzz/seeds/$t" -runs="$RUNS" -max_len=4096 -rss_limit_mb=2048 -timeout=10 \
      -artifact_prefix="$crashes/" -print_final_stats=1 >"$log" 2>&1; then result=ok; else result="FAILED ($log)"; failed=1; fi
  t1=$(date +%s.%N)
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  secs=$(echo "$t1 - $t0" | bc)
  printf '%-22s %10s %8.1f %10.0f %s\n' "fuzz_$t" "$execs" "$secs" "$(echo "$execs / $secs" | bc -l)" "$result"
  lenient=$(grep -c '^finding (lenient)' "$log" || true)
  [ "$lenient" = 0 ] || { echo "  $lenient distinct foreign exceptions (lenient target), e.g.:"; grep -h '^finding (lenient)' "$log" | head -5 | sed 's/^/    /'; }
done
exit $failed
