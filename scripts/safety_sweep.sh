#!/usr/bin/env bash
# The safe-flight check: all three strategies x seeds x 600 s on the bundled office, on the
# Replica office_0 scan (configs/replica_office0.yaml; its mesh comes from the workplace's
# shared/scenes, or --set scene.mesh=...) and on the bundled building (configs/building.yaml),
# with seeded take-off poses, then the safety table
# (scripts/safety_summary.py): crashes, pinned runs, recoveries, emergency stops and
# min_clearance. Exit 0 when no run crashed, was pinned or braked in an emergency stop and
# every min_clearance is at least the run's feasibility.safety_margin.
#   scripts/safety_sweep.sh [--out DIR] [--seeds 1-10] [--duration 600] [-j N]
set -euo pipefail
cd "$(dirname "$0")/.."
out=results/sweeps/safety seeds=1-10 duration=600 jobs=$(nproc)
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --duration) duration=$2; shift 2 ;;
    -j) jobs=$2; shift 2 ;;
    -h|--help) sed -n 2,9p "$0"; exit 0 ;;
    *) echo "safety_sweep.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
# Take-off drawn from the seed within +-0.3 m horizontally, +-0.1 m in height, any heading.
jitter=(--set 'run.start_jitter=[0.3,0.3,0.1]' --set run.start_yaw_jitter_deg=180)
# A run that crashes makes sweep.sh exit 1; the table below is the verdict.
scripts/sweep.sh --out "$out/office" --config 'configs/{strategy}.yaml' --seeds "$seeds" \
  --duration "$duration" -j "$jobs" "${jitter[@]}" || true
scripts/sweep.sh --out "$out/replica_office0" --config configs/replica_office0.yaml \
  --seeds "$seeds" --duration "$duration" -j "$jobs" "${jitter[@]}" || true
scripts/sweep.sh --out "$out/building" --config configs/building.yaml \
  --seeds "$seeds" --duration "$duration" -j "$jobs" "${jitter[@]}" || true
exec scripts/safety_summary.py "$out/office" "$out/replica_office0" "$out/building" \
  --markdown "$out/safety.md"
