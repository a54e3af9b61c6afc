#!/usr/bin/env bash
# The strategy comparison of issue 11 (results/README.md): the three strategies x seeds x 600 s
# with seeded take-off poses on the bundled office, the 2 x 2 ablation planner term (mi_mi,
# cmi_mi) x thermal association (first_occupied, dependent), the office again with a filter
# that knows the sensor noise (map.thermal_noise: occupancy_plus_sensor) and with every
# thermal pixel credited in full (planner.thermal_pixels: per_pixel, the balance of the two
# terms before the per-cell credit), the bundled building and the Replica office_0 scan;
# then scripts/compare.py on each and scripts/ablation.py on the 2 x 2.
#   scripts/comparison_sweep.sh [--out DIR] [--seeds 1-20] [--scene-seeds 1-20]
#                               [--noise-seeds 1-10] [--duration 600] [-j N]
# --seeds: the office and the ablation; --scene-seeds: building and Replica; --noise-seeds:
# the occupancy_plus_sensor and per_pixel offices. Re-running skips complete runs (scripts/sweep.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
out=results/sweeps/comparison seeds=1-20 scene_seeds="" noise_seeds=1-10 duration=600
jobs=$(nproc)
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --scene-seeds) scene_seeds=$2; shift 2 ;;
    --noise-seeds) noise_seeds=$2; shift 2 ;;
    --duration) duration=$2; shift 2 ;;
    -j) jobs=$2; shift 2 ;;
    -h|--help) sed -n 2,13p "$0"; exit 0 ;;
    *) echo "comparison_sweep.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
scene_seeds=${scene_seeds:-$seeds}
PY=/usr/bin/python3
# Take-off drawn from the seed within +-0.3 m horizontally, +-0.1 m in height, any heading:
# N seeds are N different runs, not N noise draws of one. A run that crashes makes sweep.sh
# exit 1; it is a result all the same (compare.py lists and excludes it), so go on.
common=(--duration "$duration" -j "$jobs" --set 'run.start_jitter=[0.3,0.3,0.1]'
  --set run.start_yaw_jitter_deg=180)

scripts/sweep.sh --out "$out/office" --config 'configs/{strategy}.yaml' --seeds "$seeds" \
  "${common[@]}" || true

# The ablation's diagonal (each strategy with its own default association) is the office
# sweep itself: its runs are copied under the ablation's names (same resolved config, same
# bytes) and sweep.sh skips them; only the two crossed cells are run.
abl="$out/ablation"
for pair in mi_mi:first_occupied cmi_mi:dependent; do
  s=${pair%%:*} a=${pair##*:}
  for run in "$out/office/$s"/seed_*; do
    [ -d "$run" ] || continue
    dst="$abl/$s/$(basename "$run")__map.thermal_association=$a"
    [ -e "$dst" ] || { mkdir -p "$abl/$s"; cp -r "$run" "$dst"; }
  done
done
scripts/sweep.sh --out "$abl" --config 'configs/{strategy}.yaml' --strategies mi_mi,cmi_mi \
  --seeds "$seeds" --grid map.thermal_association=first_occupied,dependent "${common[@]}" || true

scripts/sweep.sh --out "$out/office_sensor_noise" --config 'configs/{strategy}.yaml' \
  --seeds "$noise_seeds" --set map.thermal_noise=occupancy_plus_sensor "${common[@]}" || true
scripts/sweep.sh --out "$out/office_per_pixel" --config 'configs/{strategy}.yaml' \
  --seeds "$noise_seeds" --set planner.thermal_pixels=per_pixel "${common[@]}" || true
scripts/sweep.sh --out "$out/building" --config configs/building.yaml --seeds "$scene_seeds" \
  "${common[@]}" || true
scripts/sweep.sh --out "$out/replica_office0" --config configs/replica_office0.yaml \
  --seeds "$scene_seeds" "${common[@]}" || true

for d in office office_sensor_noise office_per_pixel building replica_office0; do
  "$PY" scripts/compare.py "$out/$d" --out "$out/$d/compare" >/dev/null
done
"$PY" scripts/compare.py "$abl" --out "$abl/compare" >/dev/null
exec "$PY" scripts/ablation.py "$abl" --out "$abl/compare/ablation.md"
