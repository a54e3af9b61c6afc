#!/usr/bin/env bash
# The speed figures (issue 12): builds, runs the micro-benchmarks and 600 s runs of the default
# office config, and prints one `name: value` line per figure on stdout (progress on stderr).
# Every figure is the median of --reps repetitions (>= 3); every ratio is taken within one
# process (micro-benchmarks, repetitions interleaved) or between runs of the same repetition
# (run figures), so that the load of a shared machine cancels as far as it can.
#   scripts/bench.sh [--reps N] [--duration S] [--no-build]     (BUILD_DIR, default build/)
# Run figures, each a run of `mmexplore run --strategy S --duration 600` (seed 1):
#   realtime_factor_mi, _mi_mi, _cmi_mi      one thread (OMP_NUM_THREADS=1)
#   realtime_factor_cmi_mi_2t                two threads
#   realtime_factor_cmi_mi_2t_loaded         two threads while a busy loop occupies one core
#   ratio_cmi_mi_2t, ratio_cmi_mi_2t_loaded  the two above over the one-thread run of the
#                                            same repetition
#   plan_ms_median                           median planning step (plans.csv wall_ms of the
#                                            steps that planned, candidates > 0), 1 thread
#   peak_rss_mb                              peak resident memory of the 1-thread cmi_mi run
# Micro-benchmarks (build/tests/bench_*, one thread):
#   tof_rays_per_s        bench_sensors BM_ToFFrames/1 (80 x 64 rays a frame, noise included)
#   map_beams_per_s       bench_map BM_VoxelMap/tof/100/1 (ToF frames into the map, 0.1 m)
#   dda_beams_per_s       bench_map BM_Traverse/100 (the bare traversal of the same beams)
#   map_beams_per_s_2t    bench_map BM_VoxelMap/tof/100/2 (the same, two map threads, wall time)
#   map_2t_ratio          map_beams_per_s_2t / map_beams_per_s
#   map_vs_dda            map_beams_per_s / dda_beams_per_s
#   map_vs_dense          map_beams_per_s / BM_DenseReference/100 (the same integration over
#                         dense arrays, as the map stored its cells before the blocks)
#   map_vs_octomap        map_beams_per_s / OctoMap insertPointCloud on the same frames
#   csqmi_beams_per_s     bench_info BM_CsqmiBeam/48/4 (48 cells a beam, 4-sigma truncation)
set -euo pipefail
cd "$(dirname "$0")/.."
reps=3 duration=600 build_first=1
while [ $# -gt 0 ]; do
  case "$1" in
    --reps) reps=$2; shift 2 ;;
    --duration) duration=$2; shift 2 ;;
    --no-build) build_first=0; shift ;;
    -h|--help) sed -n 2,27p "$0"; exit 0 ;;
    *) echo "bench.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
if [ "$reps" -lt 3 ]; then echo "bench.sh: --reps must be at least 3" >&2; exit 2; fi
build=${BUILD_DIR:-build}
if [ "$build_first" = 1 ]; then BUILD_DIR=$build scripts/setup.sh >&2; fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
bench_args=(--benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true
            --benchmark_enable_random_interleaving=true --benchmark_out_format=json)
echo "bench.sh: micro-benchmarks" >&2
"$build/tests/bench_sensors" --benchmark_filter='^BM_ToFFrames/1/' "${bench_args[@]}" \
  --benchmark_out="$work/sensors.json" >&2
"$build/tests/bench_map" \
  --benchmark_filter='^BM_VoxelMap/tof/100/1$|^BM_VoxelMap/tof/100/2/real_time$|^BM_Traverse/100$|^BM_DenseReference/100$|^BM_OctoMap/100/0$' \
  "${bench_args[@]}" --benchmark_out="$work/map.json" >&2
"$build/tests/bench_info" --benchmark_filter='^BM_CsqmiBeam/48/4$' "${bench_args[@]}" \
  --benchmark_out="$work/info.json" >&2

/usr/bin/python3 - "$build/apps/mmexplore" "$duration" "$reps" "$work" <<'EOF'
import csv, json, os, signal, statistics, subprocess, sys

exe, duration, reps, work = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]


def medians(path):
    """Median of each benchmark's counters, by run name."""
    out = {}
    for b in json.load(open(path))["benchmarks"]:
        if b.get("aggregate_name") == "median":
            out[b["run_name"]] = b
    return out


def run(strategy, threads, busy, rep):
    """One run; returns (realtime factor, median plan ms, peak RSS MiB)."""
    out = os.path.join(work, f"{strategy}_{threads}_{busy}_{rep}")
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    loop = subprocess.Popen(["bash", "-c", "while :; do :; done"]) if busy else None
    try:
        p = subprocess.Popen([exe, "run", "--strategy", strategy, "--duration", duration,
                              "--out", out, "--quiet", "--force"], env=env)
        _, status, usage = os.wait4(p.pid, 0)
    finally:
        if loop:
            loop.send_signal(signal.SIGKILL)
            loop.wait()
    if status != 0:
        sys.exit(f"bench.sh: {strategy} run with {threads} thread(s) failed ({status})")
    summary = json.load(open(os.path.join(out, "summary.json")))
    with open(os.path.join(out, "plans.csv")) as f:
        # Steps that planned: a global move at cruise makes no local plan (candidates 0).
        plan_ms = statistics.median(float(r["wall_ms"]) for r in csv.DictReader(f)
                                    if int(r["candidates"]) > 0)
    return summary["realtime_factor"], plan_ms, usage.ru_maxrss / 1024.0


# Repetitions outermost, so that each repetition's runs see the same state of the machine.
rf = {k: [] for k in ("mi", "mi_mi", "cmi_mi", "cmi_mi_2t", "cmi_mi_2t_loaded")}
ratio_2t, ratio_loaded, plan_ms, rss = [], [], [], []
for rep in range(reps):
    print(f"bench.sh: runs, repetition {rep + 1} of {reps}", file=sys.stderr)
    for s in ("mi", "mi_mi"):
        rf[s].append(run(s, 1, False, rep)[0])
    one, ms, mb = run("cmi_mi", 1, False, rep)
    two = run("cmi_mi", 2, False, rep)[0]
    loaded = run("cmi_mi", 2, True, rep)[0]
    rf["cmi_mi"].append(one)
    rf["cmi_mi_2t"].append(two)
    rf["cmi_mi_2t_loaded"].append(loaded)
    ratio_2t.append(two / one)
    ratio_loaded.append(loaded / one)
    plan_ms.append(ms)
    rss.append(mb)

sensors = medians(os.path.join(work, "sensors.json"))
maps = medians(os.path.join(work, "map.json"))
info = medians(os.path.join(work, "info.json"))
tof = next(v for k, v in sensors.items() if k.startswith("BM_ToFFrames/1/"))["rays_per_s"]
map_rate = maps["BM_VoxelMap/tof/100/1"]["beams_per_s"]
map_rate_2t = maps["BM_VoxelMap/tof/100/2/real_time"]["beams_per_s"]
dda = maps["BM_Traverse/100"]["beams_per_s"]
dense = maps["BM_DenseReference/100"]["beams_per_s"]
octo = maps["BM_OctoMap/100/0"]["beams_per_s"]
m = statistics.median
figures = [(f"realtime_factor_{k}", m(v), 1) for k, v in rf.items()]
figures += [("ratio_cmi_mi_2t", m(ratio_2t), 2), ("ratio_cmi_mi_2t_loaded", m(ratio_loaded), 2),
            ("plan_ms_median", m(plan_ms), 3), ("tof_rays_per_s", tof, 0),
            ("map_beams_per_s", map_rate, 0), ("map_beams_per_s_2t", map_rate_2t, 0),
            ("map_2t_ratio", map_rate_2t / map_rate, 2), ("dda_beams_per_s", dda, 0),
            ("map_vs_dda", map_rate / dda, 2), ("map_vs_dense", map_rate / dense, 2),
            ("map_vs_octomap", map_rate / octo, 1),
            ("csqmi_beams_per_s", info["BM_CsqmiBeam/48/4"]["items_per_second"], 0),
            ("peak_rss_mb", m(rss), 1)]
for name, value, digits in figures:
    print(f"{name}: {value:.{digits}f}")
EOF
