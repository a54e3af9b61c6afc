#!/usr/bin/env bash
# Builds the libFuzzer targets (clang 14, ASan + UBSan, their own build folder) and runs each
# on its seed corpus tests/fuzz/corpus/<target>/ (replayed first: crashes found earlier stay
# there as regression inputs).
#   scripts/fuzz.sh [SECONDS]          seconds per target (default 60)
#   FUZZ_BUILD_DIR=dir scripts/fuzz.sh  build folder (default build-fuzz)
# Fails on any crash, leak, timeout or out-of-memory, in the project's code or in a library's
# (assimp's included: the mesh checks in src/scene/ply_check.cpp let only well-formed files
# reach it); the input that caused it is written to FUZZ_BUILD_DIR/artifacts/<target>/ (fix
# the bug, then copy it into the corpus folder).
# Inputs found meanwhile go to FUZZ_BUILD_DIR/corpus/<target>/, not into the repository.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${1:-60}
BUILD=${FUZZ_BUILD_DIR:-build-fuzz}
JOBS=${JOBS:-$(nproc)}
CXX_FUZZ=${CXX_FUZZ:-clang++-14}
CC_FUZZ=${CC_FUZZ:-clang-14}

if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  CC=$CC_FUZZ CXX=$CXX_FUZZ cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DMMX_SANITIZE=ON \
    -DMMX_FUZZ=ON -DMMX_BUILD_TESTS=OFF -DMMX_BUILD_BENCHMARKS=OFF >/dev/null
fi
cmake --build "$BUILD" -j "$JOBS" --target fuzz_config fuzz_mesh >/dev/null

# Dictionary of the config target: every key name of the reference (configs/README.md, kept
# current by a unit test), so that new keys are fuzzed without editing anything here.
dict="$BUILD/config.dict"
# shellcheck disable=SC2016  # the backquotes are the markdown's, not a command
sed -n 's/^| `\([^`]*\)`.*/\1/p' configs/README.md | tr '.' '\n' | sed 's/\[\]//' | sort -u |
  sed 's/.*/"&:"/' >"$dict"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/tests/fuzz/lsan.supp}
# A fixed seed by default, so that CI fuzzes the same inputs each time (FUZZ_SEED=0: random).
SEED=${FUZZ_SEED:-1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# One target: its verdict and stats into $BUILD/fuzz_<name>.result (printed in order below).
fuzz_one() {
  local target=$1 name=${1#fuzz_}
  local work="$BUILD/corpus/$name" art="$BUILD/artifacts/$name" log="$BUILD/fuzz_$name.log"
  local result="$BUILD/fuzz_$name.result"
  mkdir -p "$work" "$art"
  local extra=()
  [ "$name" = config ] && extra+=(-dict="$dict")
  if "$BUILD/tests/fuzz/$target" -max_total_time="$SECONDS_PER_TARGET" -timeout=20 \
    -rss_limit_mb=2560 -max_len=65536 -seed="$SEED" -print_final_stats=1 -artifact_prefix="$art/" \
    "${extra[@]}" "$work" "tests/fuzz/corpus/$name" >"$log" 2>&1; then
    grep -E "^stat::number_of_executed_units|^stat::new_units_added" "$log" | tr '\n' ' ' >"$result"
    echo >>"$result"
  else
    {
      echo "FAILED: fuzz $name; input in $art/, log $log"
      grep -E "ERROR|SUMMARY|==[0-9]+==|runtime error" "$log" | head -20
    } >"$result"
    return 1
  fi
}

# Each fuzzer is one process on one core: with two or more cores they run side by side (the
# time per target stays SECONDS_PER_TARGET; the step takes that once, not once per target).
targets=(fuzz_config fuzz_mesh)
status=0
pids=()
for target in "${targets[@]}"; do
  rm -f "$BUILD/fuzz_${target#fuzz_}.result"
  if [ "$JOBS" -ge 2 ]; then
    fuzz_one "$target" &
    pids+=($!)
  else
    fuzz_one "$target" || status=1
  fi
done
for pid in "${pids[@]}"; do wait "$pid" || status=1; done
for target in "${targets[@]}"; do
  echo "== fuzz ${target#fuzz_}: ${SECONDS_PER_TARGET} s"
  cat "$BUILD/fuzz_${target#fuzz_}.result" 2>/dev/null || echo "FAILED: fuzz ${target#fuzz_}: no result"
done
exit $status
