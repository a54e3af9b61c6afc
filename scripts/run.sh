#!/usr/bin/env bash
# Set-up if needed, then the main job on the bundled defaults: the default experiment
# (office scene, cmi_mi, configs/default.yaml) into a fresh folder under results/runs/.
# Extra arguments go to `mmexplore run`.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
exec build/apps/mmexplore run "$@"
