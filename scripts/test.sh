#!/usr/bin/env bash
# Set-up if needed, then every test: the GoogleTest suites through ctest, then the script
# checks (formatting, entropy-curve regression), then the sanitizer step
# (scripts/test_sanitized.sh: ASan + UBSan build, unit tests, a 60 s run per strategy, each
# fuzz target for 60 s). MMX_SANITIZE_STEP=0 skips that step (about 8.5 min on 2 cores from
# scratch, 5 min on a warm build folder; the whole command about 15.5 min on a clean clone).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
BUILD_DIR=${BUILD_DIR:-build}
status=0
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$(nproc)" || status=1
for check in tests/scripts/check_*.sh; do
  [ -e "$check" ] || continue
  echo "== $check"
  if ! bash "$check" "$BUILD_DIR"; then
    echo "FAILED: $check"
    status=1
  fi
done
if [ "${MMX_SANITIZE_STEP:-1}" != 0 ]; then
  echo "== scripts/test_sanitized.sh"
  start=$(date +%s)
  if ! scripts/test_sanitized.sh; then
    echo "FAILED: scripts/test_sanitized.sh"
    status=1
  fi
  echo "sanitizer step: $(($(date +%s) - start)) s"
fi
exit $status
