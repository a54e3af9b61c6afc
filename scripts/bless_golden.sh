#!/usr/bin/env bash
# Re-generates the golden entropy curves tests/golden/<strategy>.csv from fresh short runs
# (the runs of tests/golden/regression.env, the same ones tests/scripts/check_regression.sh
# makes), shows how they differ from the current ones, and records where they came from in
# tests/golden/PROVENANCE. Review and commit the result yourself; the procedure is in
# tests/golden/README.md.
#   scripts/bless_golden.sh [BUILD_DIR]       (default: build)
# MMX_GOLDEN_DIR=DIR blesses another golden folder (it must hold a regression.env).
set -euo pipefail
build=${1:-build}
case "$build" in /*) ;; *) build="$(pwd)/$build" ;; esac
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
GOLDEN=${MMX_GOLDEN_DIR:-$ROOT/tests/golden}
[ -f "$GOLDEN/regression.env" ] || { echo "bless_golden.sh: $GOLDEN/regression.env not found" >&2; exit 2; }
# shellcheck source=tests/scripts/regression_runs.sh
. tests/scripts/regression_runs.sh
exe="$build/apps/mmexplore"
mmx_has_run "$exe" || { echo "bless_golden.sh: $exe has no 'run' subcommand (build it: scripts/setup.sh)" >&2; exit 2; }

if [ -n "$(git status --porcelain --untracked-files=no -- . ':!tests/golden' 2>/dev/null)" ]; then
  echo "bless_golden.sh: warning: the work tree has uncommitted changes; the golden curves will" >&2
  echo "  come from a build that no commit reproduces (PROVENANCE records it as dirty)" >&2
fi

# The revision before anything here is rewritten (the new curves themselves would make it
# "-dirty"); the warning above says whether the rest of the tree is clean.
revision=$(git describe --always --abbrev=10 2>/dev/null || echo unknown)
if [ -n "$(git status --porcelain --untracked-files=no -- . ':!tests/golden' 2>/dev/null)" ]; then
  revision="$revision-dirty"
fi
work=$(mktemp -d "${TMPDIR:-/tmp}/mmx-bless.XXXXXX")
trap 'rm -rf "$work"' EXIT
echo "bless: short runs into $work"
mmx_regression_runs "$exe" "$work"

shopt -s nullglob
old=("$GOLDEN"/*.csv)
if [ ${#old[@]} -gt 0 ]; then
  echo "bless: the fresh curves against the current golden ones (FAIL = what changes):"
  /usr/bin/python3 scripts/check_regression.py --golden "$GOLDEN" --runs "$work" || true
fi

# shellcheck source=tests/golden/regression.env
. "$GOLDEN/regression.env"
rm -f "$GOLDEN"/*.csv
for s in $MMX_REG_STRATEGIES; do
  cp "$work/$s/entropy.csv" "$GOLDEN/$s.csv"
done
{
  echo "# Written by scripts/bless_golden.sh; the golden curves come from these runs."
  echo "blessed_utc: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "git: $revision"
  echo "runner: $("$exe" --version 2>/dev/null | head -n 1 || echo unknown)"
  echo "host: $(uname -srm)"
  echo "strategies: $MMX_REG_STRATEGIES"
  echo "seed: $MMX_REG_SEED"
  echo "duration_s: $MMX_REG_DURATION"
  echo "config: ${MMX_REG_CONFIG:-<runner default>}"
  echo "sets: ${MMX_REG_SETS[*]+"${MMX_REG_SETS[*]}"}"
} >"$GOLDEN/PROVENANCE"
echo "bless: wrote $(for s in $MMX_REG_STRATEGIES; do printf '%s.csv ' "$s"; done)and PROVENANCE in $GOLDEN"
echo "bless: now review (git diff tests/golden) and commit them with the reason for the change"
