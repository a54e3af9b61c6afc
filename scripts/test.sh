#!/usr/bin/env bash
# Set-up if needed, then every test: the GoogleTest suites through ctest, then the script
# checks (formatting, entropy-curve regression).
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
exit $status
