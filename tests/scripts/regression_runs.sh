# Sourced by tests/scripts/check_regression.sh and scripts/bless_golden.sh: the short runs of
# GOLDEN/regression.env. Expects ROOT (the repository root) and GOLDEN (the golden folder,
# tests/golden unless MMX_GOLDEN_DIR says otherwise) to be set.
# shellcheck shell=bash

# mmx_has_run EXE: true when EXE has the `run` subcommand (its help names --strategy).
mmx_has_run() {
  [ -x "$1" ] || return 1
  "$1" run --help 2>&1 | grep -q -- '--strategy'
}

# mmx_regression_runs EXE OUT_DIR: runs every strategy into OUT_DIR/<strategy>; on a failed
# run prints the end of its log and returns 1.
mmx_regression_runs() {
  local exe=$1 out=$2 s args rc
  # shellcheck source=tests/golden/regression.env
  . "$GOLDEN/regression.env"
  mkdir -p "$out"
  for s in $MMX_REG_STRATEGIES; do
    args=(run --strategy "$s" --seed "$MMX_REG_SEED" --duration "$MMX_REG_DURATION"
          --out "$out/$s" --quiet)
    [ -n "$MMX_REG_CONFIG" ] && args+=(--config "$ROOT/$MMX_REG_CONFIG")
    for kv in "${MMX_REG_SETS[@]+"${MMX_REG_SETS[@]}"}"; do args+=(--set "$kv"); done
    echo "  $exe ${args[*]}"
    rc=0
    timeout "$MMX_REG_TIMEOUT" "$exe" "${args[@]}" >"$out/$s.log" 2>&1 || rc=$?
    if [ "$rc" -ne 0 ]; then
      echo "run $s failed (exit $rc$([ "$rc" -eq 124 ] && echo ", timed out after ${MMX_REG_TIMEOUT}s")); end of $out/$s.log:"
      tail -n 20 "$out/$s.log"
      return 1
    fi
  done
}
