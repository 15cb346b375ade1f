#!/usr/bin/env bash
# Sanitizer builds and fuzzing, after the normal build and tests (CI calls this when its time budget allows):
#   1. build-asan (clang, ASan + UBSan + libFuzzer coverage): the unit tests, one end-to-end `sim` + `run` with the
#      mapping thread and the detector, then every fuzz target for ILSLAM_FUZZ_SECONDS (20 s) on the seed corpora;
#   2. build-tsan (clang, ThreadSanitizer): `run` with the mapping thread and --async-detection (the threaded
#      pipeline); any report not suppressed in scripts/sanitizers/tsan.supp (third-party libraries only) fails.
# --quick: the bad-input, stress, interruption and I/O tests instead of all tests, 5 s per fuzz target, a shorter
# end-to-end sequence. --ci: what fits CI's budget after the tests: the file-parser fuzzers built from their own
# sources (fuzz/build_quick.sh, a few minutes) and run ILSLAM_FUZZ_SECONDS (10) each; no full sanitizer build.
# Figures and the reasons for each suppression: docs/reliability.md.
# Environment: ILSLAM_JOBS (2), ILSLAM_FUZZ_SECONDS, CC/CXX (clang-14), ILSLAM_CHECK_SKIP="tsan fuzz ..." to skip
# steps (asan-build asan-tests asan-e2e fuzz tsan).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
QUICK=0
CI=0
for arg in "$@"; do
  case "$arg" in
    --quick) QUICK=1 ;;
    --ci) CI=1 ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    *) echo "error: unknown argument '$arg' (expected --quick or --ci)" >&2; exit 1 ;;
  esac
done
JOBS=${ILSLAM_JOBS:-2}
FUZZ_SECONDS=${ILSLAM_FUZZ_SECONDS:-$([ $QUICK = 1 ] && echo 5 || echo 20)}
SECONDS_E2E=$([ $QUICK = 1 ] && echo 1.5 || echo 3)
CXX_CLANG=${CXX:-$(command -v clang++-14 || command -v clang++)}
CC_CLANG=${CC:-$(command -v clang-14 || command -v clang)}
SKIP=" ${ILSLAM_CHECK_SKIP:-} "
SUPP="$ROOT/scripts/sanitizers"
WORK="$ROOT/build-asan/check"
START=$(date +%s)
declare -a SUMMARY=()
skip() { [[ "$SKIP" == *" $1 "* ]]; }
step() {  # step NAME COMMAND...: runs and times one step
  local name=$1; shift
  local t0; t0=$(date +%s)
  echo "== $name"
  "$@"
  SUMMARY+=("$(printf '%-12s %5d s' "$name" $(( $(date +%s) - t0 )))")
}

# Sanitizer settings: stop at the first error, with stacks; the leak check of ASan is on (LSan).
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:strict_init_order=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$SUPP/lsan.supp:print_suppressions=0"
export ILSLAM_SLOW_BUILD=1  # timing bounds in the tests allow for the slow-down

configure_asan() {
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
    -DCMAKE_CXX_COMPILER="$CXX_CLANG" -DCMAKE_C_COMPILER="$CC_CLANG" -DILSLAM_BUILD_FUZZERS=ON \
    -DILSLAM_BUILD_BENCH=OFF >/dev/null
  cmake --build build-asan -j"$JOBS" --target ilslam_cli ilslam_tests ilslam_fuzzers
}

asan_tests() {
  local filter=()
  [ $QUICK = 1 ] && filter=(-R 'BadInput|BadSettings|Stress|Interruption|Association|TumDataset|TrajectoryIo|Camera')
  # BadSettings: the settings module's validation (issue 18) is being rewritten; listed apart until it lands.
  ctest --test-dir build-asan -j"$JOBS" --output-on-failure --timeout 900 "${filter[@]}" -E "${ILSLAM_CHECK_EXCLUDE:-^$}"
}

e2e() {  # one end-to-end run: $1 = build folder; the rest: extra `run` options
  local build=$1; shift
  local seq="$WORK/e2e_seq"
  [ -f "$seq/meta.json" ] || "$build/bin/ilslam" sim --preset walking_xyz --seconds "$SECONDS_E2E" --out "$seq"
  "$build/bin/ilslam" run --dataset "$seq" --out "$WORK/e2e_$(basename "$build")" --detector-backend opencv "$@"
}

fuzz_all() {
  local total=0
  for t in tum_list associations trajectory detections settings meta_json map_file; do
    local corpus="$WORK/corpus/$t"
    mkdir -p "$corpus" "$WORK/crashes/$t"
    local log="$WORK/fuzz_$t.log"
    # -rss_limit_mb: a parser must not need more than this for an input of -max_len bytes.
    if ! "build-asan/bin/fuzz_$t" "$corpus" "fuzz/seeds/$t" -max_total_time="$FUZZ_SECONDS" -max_len=4096 \
        -rss_limit_mb=2048 -timeout=10 -artifact_prefix="$WORK/crashes/$t/" -print_final_stats=1 >"$log" 2>&1; then
      echo "fuzz_$t found a problem: see $log and $WORK/crashes/$t/" >&2
      tail -30 "$log" >&2
      return 1
    fi
    local runs; runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
    printf '  fuzz_%-13s %9s inputs in %s s\n' "$t" "$runs" "$FUZZ_SECONDS"
    grep -h '^finding (lenient)' "$log" | sort -u | head -5 | sed 's/^/    /' || true
    total=$((total + runs))
  done
  echo "  $total inputs in all"
}

configure_tsan() {
  cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
    -DCMAKE_CXX_COMPILER="$CXX_CLANG" -DCMAKE_C_COMPILER="$CC_CLANG" -DCMAKE_CXX_FLAGS="-fsanitize=thread" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" -DILSLAM_BUILD_TESTS=OFF -DILSLAM_BUILD_BENCH=OFF >/dev/null
  cmake --build build-tsan -j"$JOBS" --target ilslam_cli
}

tsan_run() {
  local log="$WORK/tsan.log"
  # exitcode=66: a report fails the run (and so this script) even when the program itself succeeded.
  TSAN_OPTIONS="suppressions=$SUPP/tsan.supp:print_suppressions=1:halt_on_error=0:exitcode=66:history_size=4:second_deadlock_stack=1" \
    e2e build-tsan --async-detection 2>"$log" || { grep -c '^WARNING: ThreadSanitizer' "$log" >&2 || true;
      grep -A30 -m3 '^WARNING: ThreadSanitizer' "$log" >&2; echo "ThreadSanitizer reports: $log" >&2; return 1; }
  echo "  ThreadSanitizer: no reports from our code; third-party suppressions matched:"
  grep -h -A12 'ThreadSanitizer: Matched' "$log" | grep -E '^ *[0-9]+ ' | sed 's/^ */    /' || echo "    none"
}

if [ $CI = 1 ]; then
  # The parsers' fuzzers only (fuzz_settings needs the whole instrumented library): build-fuzz/bin.
  step fuzz-build bash fuzz/build_quick.sh
  ILSLAM_FUZZ_SECONDS=${ILSLAM_FUZZ_SECONDS:-10}
  for t in tum_list associations trajectory detections meta_json map_file; do
    corpus="build-fuzz/corpus/$t"; mkdir -p "$corpus" build-fuzz/crashes
    log="build-fuzz/fuzz_$t.log"
    if ! build-fuzz/bin/fuzz_$t "$corpus" "fuzz/seeds/$t" -max_total_time="$ILSLAM_FUZZ_SECONDS" -max_len=4096 \
        -rss_limit_mb=2048 -timeout=10 -artifact_prefix=build-fuzz/crashes/ -print_final_stats=1 >"$log" 2>&1; then
      echo "fuzz_$t found a problem: see $log and build-fuzz/crashes/" >&2; tail -30 "$log" >&2; exit 1
    fi
    printf '  fuzz_%-13s %9s inputs in %s s\n' "$t" \
      "$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$')" "$ILSLAM_FUZZ_SECONDS"
  done
  echo "== check.sh --ci passed in $(( $(date +%s) - START )) s"
  exit 0
fi

mkdir -p "$WORK"
skip asan-build || step asan-build configure_asan
skip asan-tests || step asan-tests asan_tests
skip asan-e2e || step asan-e2e e2e build-asan
skip fuzz || step fuzz fuzz_all
skip tsan-build || step tsan-build configure_tsan
skip tsan || step tsan tsan_run
echo "== check.sh $([ $QUICK = 1 ] && echo --quick) passed in $(( $(date +%s) - START )) s"
printf '  %s\n' "${SUMMARY[@]}"
