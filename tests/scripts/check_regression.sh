#!/usr/bin/env bash
# CI regression on entropy curves: the short fixed-seed runs of tests/golden/regression.env,
# one per strategy, through BUILD_DIR/apps/mmexplore, checked against tests/golden/<strategy>.csv
# by scripts/check_regression.py (tolerances: tests/golden/README.md).
#   tests/scripts/check_regression.sh [BUILD_DIR]       (default: build)
# Exits 0 with a line saying SKIPPED while the runner has no `run` subcommand or there are no
# golden curves yet; keeps the run folders of a failed check and prints where they are.
# MMX_GOLDEN_DIR=DIR checks against another golden folder (the script tests use it).
set -euo pipefail
build=${1:-build}
case "$build" in /*) ;; *) build="$(pwd)/$build" ;; esac
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$ROOT"
GOLDEN=${MMX_GOLDEN_DIR:-$ROOT/tests/golden}
# shellcheck source=tests/scripts/regression_runs.sh
. tests/scripts/regression_runs.sh
exe="$build/apps/mmexplore"

if ! mmx_has_run "$exe"; then
  echo "regression: SKIPPED: $exe has no 'run' subcommand yet"
  exit 0
fi
shopt -s nullglob
golden=("$GOLDEN"/*.csv)
if [ ${#golden[@]} -eq 0 ]; then
  echo "regression: SKIPPED: no golden curves in $GOLDEN (make them with scripts/bless_golden.sh)"
  exit 0
fi

work=$(mktemp -d "${TMPDIR:-/tmp}/mmx-regression.XXXXXX")
echo "regression: short runs into $work"
if ! mmx_regression_runs "$exe" "$work"; then
  echo "regression: FAILED: a run failed; run folders kept in $work"
  exit 1
fi
if /usr/bin/python3 scripts/check_regression.py --golden "$GOLDEN" --runs "$work"; then
  rm -rf "$work"
  echo "regression: ok"
else
  echo "regression: FAILED: curves depart from $GOLDEN; run folders kept in $work"
  echo "  if the change is intended, re-bless: scripts/bless_golden.sh $build (see tests/golden/README.md)"
  exit 1
fi
