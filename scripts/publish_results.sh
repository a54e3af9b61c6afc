#!/usr/bin/env bash
# Copies what results/README.md quotes from a comparison sweep (scripts/comparison_sweep.sh
# --out SWEEP) into results/: per run summary.json (and entropy.csv for the office and the
# building, global.csv for the building), each sweep's statistics (compare/), and for the
# office and the building the figures (plot_entropy.py: Fig. 3a/3b, coverage, people found;
# plot_trajectories.py: Fig. 4). The old copies are replaced, so runs that are gone go too.
#   scripts/publish_results.sh [--any-revision] [SWEEP] [RESULTS]
#                                    (defaults: results/sweeps/comparison, results)
# Reference results come from one clean commit: every run's summary.json must name the same
# git revision, without "-dirty" (a sweep resumed after a rebuild skips its complete runs and
# would mix runners); otherwise nothing is copied and the exit code is 2, unless
# --any-revision. The media (report, videos) are made apart: scripts/make_results_media.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
any_revision=0
if [ "${1:-}" = --any-revision ]; then
  any_revision=1
  shift
fi
sweep=${1:-results/sweeps/comparison} dst=${2:-results}
PY=/usr/bin/python3
# A part of the sweep without statistics (not run, or not finished) is left as it is in
# RESULTS, with a note.
have() {
  if [ -d "$sweep/$1/compare" ]; then return 0; fi
  echo "publish_results.sh: no $sweep/$1/compare: results for $1 left as they are" >&2
  return 1
}
[ -d "$sweep" ] || { echo "publish_results.sh: no sweep folder $sweep" >&2; exit 2; }
# The parts of a comparison sweep that are published (each below).
parts=(office building ablation office_sensor_noise office_per_pixel replica_office0)

if [ $any_revision = 0 ]; then
  "$PY" - "$sweep" "${parts[@]}" <<'PYEOF' || exit 2
import collections, glob, json, os, sys
sweep, parts = sys.argv[1], sys.argv[2:]
runs = collections.defaultdict(list)
for part in parts:
    for f in sorted(glob.glob(os.path.join(sweep, part, "*", "seed_*", "summary.json"))):
        try:
            with open(f) as fh:
                rev = str(json.load(fh).get("git", "unknown"))
        except (OSError, ValueError) as e:
            print(f"publish_results.sh: {f}: unreadable summary ({e})", file=sys.stderr)
            sys.exit(1)
        runs[rev].append(os.path.relpath(os.path.dirname(f), sweep))
dirty = [r for r in runs if r.endswith("-dirty") or r == "unknown"]
if len(runs) > 1 or dirty:
    said = "; ".join(f"{r}: {len(v)} runs, e.g. {v[0]}" for r, v in sorted(runs.items()))
    why = "more than one runner revision" if len(runs) > 1 else "a runner built from a dirty tree"
    print(f"publish_results.sh: the runs of {sweep} were made by {why} ({said}). Reference "
          "results come from one clean commit: re-run the sweep into a fresh --out with a "
          "runner built from a clean tree, or pass --any-revision.",
          file=sys.stderr)
    sys.exit(1)
PYEOF
fi

# copy_runs SRC OUT FILE...: OUT/runs/<strategy>/<run>/FILE for every finished run of SRC.
copy_runs() {
  local src=$1 out=$2
  shift 2
  rm -rf "$out/runs"
  for run in "$src"/*/seed_*; do
    [ -f "$run/summary.json" ] || continue
    local rel=${run#"$src"/}
    mkdir -p "$out/runs/$rel"
    for f in "$@"; do
      if [ -f "$run/$f" ]; then cp "$run/$f" "$out/runs/$rel/"; fi
    done
  done
}
# copy_compare SRC OUT EXCLUDE...: SRC/compare into OUT/compare without the files named.
copy_compare() {
  local src=$1 out=$2
  shift 2
  rm -rf "$out/compare"
  mkdir -p "$out/compare"
  cp -r "$src/compare/." "$out/compare/"
  for pattern in "$@"; do find "$out/compare" -name "$pattern" -delete; done
}

if have office; then
  copy_runs "$sweep/office" "$dst/paper" summary.json entropy.csv
  copy_compare "$sweep/office" "$dst/paper"
  "$PY" scripts/plot_entropy.py "$sweep/office" --out "$dst/paper" >/dev/null
  "$PY" scripts/plot_trajectories.py "$sweep/office" --out "$dst/paper" >/dev/null
fi
if have building; then
  copy_runs "$sweep/building" "$dst/building" summary.json entropy.csv global.csv
  copy_compare "$sweep/building" "$dst/building" curves_with_bands.csv
  "$PY" scripts/plot_entropy.py "$sweep/building" --out "$dst/building" >/dev/null
  "$PY" scripts/plot_trajectories.py "$sweep/building" --out "$dst/building" >/dev/null
fi
if have ablation; then
  copy_runs "$sweep/ablation" "$dst/comparison/ablation" summary.json
  copy_compare "$sweep/ablation" "$dst/comparison/ablation" curves_with_bands.csv ablation.md
  cp "$sweep/ablation/compare/ablation.md" "$dst/comparison/ablation/ablation.md"
fi
for d in office_sensor_noise office_per_pixel replica_office0; do
  if have "$d"; then
    copy_runs "$sweep/$d" "$dst/comparison/$d" summary.json
    copy_compare "$sweep/$d" "$dst/comparison/$d" curves_with_bands.csv '*.pdf'
  fi
done
echo "published $sweep into $dst"
