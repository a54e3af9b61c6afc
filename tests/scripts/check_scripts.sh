#!/usr/bin/env bash
# The sweep, plot and regression scripts: shell syntax (and shellcheck where installed), then
# their Python unittest suites (tests/scripts/test_*.py) on synthetic run folders.
#   tests/scripts/check_scripts.sh [BUILD_DIR]     (BUILD_DIR is not used: no build needed)
set -euo pipefail
cd "$(dirname "$0")/../.."
status=0
shells=(scripts/sweep.sh scripts/sweep_slurm.sh scripts/bless_golden.sh scripts/make_results_media.sh
        tests/scripts/check_regression.sh tests/scripts/regression_runs.sh
        tests/scripts/check_scripts.sh tests/scripts/check_robustness.sh scripts/fuzz.sh
        scripts/test_sanitized.sh scripts/bench.sh scripts/publish_results.sh)
for f in "${shells[@]}"; do
  bash -n "$f" || { echo "syntax error: $f"; status=1; }
done
if command -v shellcheck >/dev/null; then
  shellcheck -x "${shells[@]}" || status=1
fi
if ! /usr/bin/python3 -c 'import matplotlib, numpy, scipy' 2>/dev/null; then
  echo "scripts: /usr/bin/python3 lacks matplotlib, numpy or scipy (apt-get install python3-matplotlib python3-numpy python3-scipy)"
  exit 1
fi
/usr/bin/python3 -m unittest discover -s tests/scripts -p 'test_*.py' || status=1
if [ $status -eq 0 ]; then echo "scripts: ok"; fi
exit $status
