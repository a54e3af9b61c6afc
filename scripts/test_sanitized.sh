#!/usr/bin/env bash
# The sanitizer step of CI (scripts/test.sh runs it): one clang build with AddressSanitizer
# and UndefinedBehaviorSanitizer (undefined behaviour stops the program) that also holds the
# libFuzzer targets, then
#   1. the GoogleTest suites,
#   2. one 60 s run per strategy (MMX_SANITIZE_RUN_SECONDS), the three side by side,
#   3. each fuzz target for 60 s on its corpus (MMX_FUZZ_SECONDS, scripts/fuzz.sh; side by side).
#   BUILD_ASAN=dir scripts/test_sanitized.sh     (default build-asan)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD_ASAN:-build-asan}
JOBS=${JOBS:-$(nproc)}
RUN_SECONDS=${MMX_SANITIZE_RUN_SECONDS:-60}
FUZZ_SECONDS=${MMX_FUZZ_SECONDS:-60}
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

# -O2, not the usual -O1: at -O1 clang leaves Eigen's accessors out of line (61 % of a
# feasibility test's time in Vector3i::coeff). Fresh-clone CI, -O1 -> -O2: build 227 -> 304 s,
# unit tests 206 -> 129 s, the three 60 s runs 58 -> 39 s (the step 555 -> 535 s). The library
# alone at -O2 and the tests at -O1 ran the unit tests in 195 s: the time is in the tests'
# own Eigen code (brute-force references) as much as in the library's.
if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  CC=clang-14 CXX=clang++-14 cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_CXX_FLAGS_RELEASE="-O2 -DNDEBUG" -DMMX_SANITIZE=ON -DMMX_FUZZ=ON \
    -DMMX_BUILD_TESTS=ON -DMMX_BUILD_BENCHMARKS=OFF >/dev/null
fi
t0=$(date +%s)
cmake --build "$BUILD" -j "$JOBS" >/dev/null
echo "sanitized build: $(($(date +%s) - t0)) s"

status=0
t0=$(date +%s)
# Excluded here (it runs in the GCC build of the main step): RandomMapTest, the feasibility
# checker against a brute force over every candidate, took about 4 min per case under
# ASan at -O1 (its first case was checked to pass with clang); the checker's code runs
# sanitized in every other feasibility test and in the sanitized runs below.
# ClosedLoopSafety (18 runs of 120 s, ~50 s each under ASan) is left to the main step too: the
# sanitized 60 s run per strategy below covers the same code. So is ClosedLoopGlobal (its
# assertions are about where a GCC-built flight goes; clang flies other trajectories): the
# global planner runs sanitized in its unit tests (tests/planning/test_global_planner.cpp).
# So is ClosedLoopInspection (how many people a GCC-built flight finds; the inspection runs
# sanitized in tests/planning/test_inspection.cpp), and ClosedLoopCheckedStop (a stop traced
# in a GCC-built flight).
# ClosedLoopKeepMargin and ClosedLoopHitKeep as well: each replays an emergency stop traced in
# a GCC-built flight (the clang-built flight of ClosedLoopHitKeep meets no stop at all).
# PlanOutcomes (three 60 s runs checking plans.csv against entropy.csv) too: the runner's
# plan rows are written in the sanitized runs below. So are four tests that repeat code the
# others run once (under ASan at -O1 22-29 s each, 112 s of the step's 511 s of test time):
# the same short run at three thread counts (Cli.SameSeedSameBytesWhateverTheThreads), 32,767
# empty map updates (SparseStorage.StampsFoldWithoutLosingUpdates), a brute-force clearance
# over every start cell (GlobalPlanner.FromAStartWhoseCellCentreIsNotClear) and the
# controller tracking every lattice candidate (TrackingTest.FollowsLatticeCandidates; the
# sanitized runs below track thousands of references).
ctest --test-dir "$BUILD" --output-on-failure -j "$JOBS" \
  -E 'RandomMapTest\.EqualsBruteForce|ClosedLoopSafety|ClosedLoopGlobal|ClosedLoopKeepMargin|ClosedLoopHitKeep|ClosedLoopInspection|ClosedLoopCheckedStop|PlanOutcomes|Cli\.SameSeedSameBytesWhateverTheThreads|SparseStorage\.StampsFoldWithoutLosingUpdates|GlobalPlanner\.FromAStartWhoseCellCentreIsNotClear|TrackingTest\.FollowsLatticeCandidates' \
  >"$BUILD/ctest.log" 2>&1 || {
  status=1
  grep -E "Failed|\*\*\*|ERROR: AddressSanitizer|runtime error" "$BUILD/ctest.log" | head -40
}
tail -3 "$BUILD/ctest.log"
echo "sanitized unit tests: $(($(date +%s) - t0)) s"

t0=$(date +%s)
work=$(mktemp -d "${TMPDIR:-/tmp}/mmx-sanitized.XXXXXX")
# The three runs side by side (the step waits for the slowest, not for the sum), reported in
# order; the CMI+MI run inspects the office's people too (global.inspect_sectors).
declare -A pid
for strategy in mi mi_mi cmi_mi; do
  extra=()
  [ "$strategy" = cmi_mi ] && extra=(--set global.inspect_sectors=6)
  "$BUILD/apps/mmexplore" run --strategy "$strategy" --seed 1 "${extra[@]}" \
    --duration "$RUN_SECONDS" --out "$work/$strategy" --quiet 2>"$work/$strategy.log" &
  pid[$strategy]=$!
done
for strategy in mi mi_mi cmi_mi; do
  if wait "${pid[$strategy]}"; then
    echo "sanitized run $strategy: ok"
  else
    status=1
    echo "FAILED: sanitized run $strategy (log $work/$strategy.log)"
    head -30 "$work/$strategy.log"
  fi
done
[ $status -eq 0 ] && rm -rf "$work"
echo "sanitized runs: $(($(date +%s) - t0)) s"

FUZZ_BUILD_DIR="$BUILD" scripts/fuzz.sh "$FUZZ_SECONDS" || status=1
exit $status
