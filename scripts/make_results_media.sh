#!/usr/bin/env bash
# The media of the reference results: the sweep report and one short video per strategy.
#   scripts/make_results_media.sh [--results DIR] [--runner EXE] [--speed S] [--fps N]
#                                 [--record-every S] [--work DIR]
# Writes, for DIR (default results/paper, holding runs/<strategy>/seed_NNN/):
#   DIR/report/index.html        scripts/report.py on DIR/runs (self-contained)
#   DIR/report/screenshot.png    the top of that page in headless Chromium (for the README)
#   DIR/media/<strategy>_seed_001.mp4   scripts/animate_run.py of seed 1 of each strategy
# The committed runs keep only entropy.csv and summary.json, so seed 1 of each strategy is run
# again (same strategy, seed, duration and take-off jitter, the default config, as
# scripts/sweep.sh ran the sweep) with --set run.record_map_every into a work folder (default: a temporary one,
# removed at the end), and its entropy.csv compared with the committed one: a difference
# says the runner is not the one that made the results (the video then shows the new run).
# Prints the size of everything written; the committed media should stay within 5 MB.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=/usr/bin/python3
results=results/paper runner=build/apps/mmexplore speed=30 fps=10 every=2 work=""
while [ $# -gt 0 ]; do
  case "$1" in
    --results) results=$2; shift 2 ;;
    --runner) runner=$2; shift 2 ;;
    --speed) speed=$2; shift 2 ;;
    --fps) fps=$2; shift 2 ;;
    --record-every) every=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "make_results_media.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -d "$results/runs" ] || { echo "make_results_media.sh: $results/runs: no such folder" >&2; exit 2; }
[ -x "$runner" ] || { echo "make_results_media.sh: $runner: build it with scripts/setup.sh" >&2; exit 2; }
cleanup=0
if [ -z "$work" ]; then work=$(mktemp -d); cleanup=1; fi
trap '[ "$cleanup" -eq 1 ] && rm -rf "$work"' EXIT

echo "== report" >&2
$PY scripts/report.py "$results/runs" --out "$results/report" \
  --title "Reference results: $(basename "$results") (seeds x strategies)"
browser=$(command -v chromium || command -v chromium-browser || true)
if [ -n "$browser" ]; then
  "$browser" --headless --no-sandbox --disable-gpu --hide-scrollbars \
    --user-data-dir="$work/chromium" --window-size=1300,2700 \
    --screenshot="$work/shot.png" "file://$(realpath "$results/report/index.html")" 2>/dev/null
  # Half size, 256 colours: the page down to the statistics table in ~0.2 MB.
  $PY -c 'import sys; from PIL import Image
im = Image.open(sys.argv[1]).convert("RGB")
im = im.resize((im.width // 2, im.height // 2), Image.LANCZOS)
im.quantize(256).save(sys.argv[2], optimize=True)' "$work/shot.png" "$results/report/screenshot.png"
else
  echo "make_results_media.sh: no chromium: no screenshot (scripts/setup.sh installs it)" >&2
fi

mkdir -p "$results/media"
for dir in "$results"/runs/*/seed_001; do
  [ -f "$dir/summary.json" ] || continue
  read -r strategy duration jitter yaw_jitter < <($PY -c 'import json, sys
s = json.load(open(sys.argv[1]))
r = s["config"]["run"]
print(s["strategy"], r["duration"], "[%s]" % ",".join(repr(float(x)) for x in r.get("start_jitter", [0, 0, 0])),
      r.get("start_yaw_jitter_deg", 0))' "$dir/summary.json")
  echo "== $strategy seed 1 ($duration s simulated, map recorded every $every s)" >&2
  out="$work/$strategy/seed_001"
  status=$($PY -c 'import sys; sys.path.insert(0, "scripts"); import mmx_runs
print(mmx_runs.run_status(sys.argv[1]))' "$out")
  if [ "$status" != complete ] || [ ! -f "$out/map_changes.bin" ]; then
    "$runner" run --quiet --strategy "$strategy" --seed 1 --duration "$duration" \
      --set "run.start_jitter=$jitter" --set "run.start_yaw_jitter_deg=$yaw_jitter" \
      --set "run.record_map_every=$every" --out "$out" --force || true
  else
    echo "   $out: already run (--work)" >&2
  fi
  if cmp -s "$out/entropy.csv" "$dir/entropy.csv"; then
    echo "   entropy.csv identical to the committed run" >&2
  else
    echo "   note: entropy.csv differs from the committed $dir (another runner revision);" \
         "the video shows this run" >&2
  fi
  $PY scripts/animate_run.py "$out" --out "$results/media/${strategy}_seed_001.mp4" \
    --speed "$speed" --fps "$fps"
done
echo "== sizes" >&2
du -ch "$results/report/index.html" "$results/report/screenshot.png" "$results"/media/*.mp4 >&2 2>/dev/null
