#!/usr/bin/env bash
# Sweep strategies x seeds (x an optional --set grid) of `mmexplore run` through GNU parallel,
# on this machine or several (--sshloginfile). One folder per run under the sweep folder:
#   <sweep>/<strategy>/seed_<NNN>[__key=value...]/   (entropy.csv, summary.json, ...)
#   <sweep>/logs/<same name>.log                     (the runner's stdout and stderr)
#   <sweep>/runs.tsv, sweep.env, todo.txt, joblog.tsv
# Re-running the same command skips complete runs (summary.json "complete": true) and re-runs
# unfinished ones with --force. Exit: 0 all done or skipped, 1 a run failed, 2 usage error,
# 130 interrupted. See scripts/README.md.
set -euo pipefail

SCRIPTS=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
PY=/usr/bin/python3
HELPER="$SCRIPTS/mmx_runs.py"

usage() {
  cat <<EOF
usage: scripts/sweep.sh --out SWEEP_DIR [options]

what to run:
  --strategies LIST     comma-separated, of mi,mi_mi,cmi_mi (default: all three)
  --seeds LIST          seeds, e.g. 1-10 or 1,2,5 or 0-4,9 (default: 1-10)
  --grid KEY=V1,V2,...  a config key swept over values (repeatable: the product is run);
                        part of the run folder name: seed_001__KEY=V1
  --set KEY=VALUE       a config override for every run (repeatable; not in the name)
  --duration SECONDS    simulated seconds per run (default: the config's)
  --config FILE         the config file for every run (default: the runner's default);
                        {strategy} in it becomes each run's strategy (configs/{strategy}.yaml)
how to run:
  -j, --jobs N          runs at once per machine (default: parallel's, one per CPU core;
                        also N% of the cores, +N or -N cores)
  --threads N           OMP_NUM_THREADS of each run (default: 1)
  --sshloginfile FILE   GNU parallel's --sshloginfile: run on several machines (the build,
                        these scripts and SWEEP_DIR must be at the same paths on each)
  --joblog FILE         GNU parallel's joblog (default: SWEEP_DIR/joblog.tsv)
  --runner EXE          the mmexplore executable (default: \$MMX_RUNNER, else
                        <repo>/build/apps/mmexplore)
  --no-validate         do not check the config first (by default each distinct
                        --config/--set/--grid combination goes through \`mmexplore validate\`
                        before any run starts)
other modes:
  --dry-run             print the run list (run / rerun / skip, and each command); run nothing
  --list                write SWEEP_DIR/runs.tsv for scripts/sweep_slurm.sh, print it, run nothing
  --status              say which runs of SWEEP_DIR/runs.tsv are complete; exit 1 if any is not
EOF
}

die() { echo "sweep.sh: $*" >&2; exit 2; }

out="" strategies="mi,mi_mi,cmi_mi" seeds="1-10" duration="" config="" jobs=""
threads=1 sshloginfile="" joblog="" runner="${MMX_RUNNER:-$SCRIPTS/../build/apps/mmexplore}"
mode=run validate=1
grid=() sets=()
need() { if [ $# -lt 2 ] || [ -z "$2" ]; then die "$1 needs a value (see --help)"; fi; }
while [ $# -gt 0 ]; do
  case "$1" in
    --out) need "$@"; out=$2; shift 2 ;;
    --strategies) need "$@"; strategies=$2; shift 2 ;;
    --seeds) need "$@"; seeds=$2; shift 2 ;;
    --grid) need "$@"; grid+=(--grid "$2"); shift 2 ;;
    --set) need "$@"; sets+=(--set "$2"); shift 2 ;;
    --duration) need "$@"; duration=$2; shift 2 ;;
    --config) need "$@"; config=$2; shift 2 ;;
    -j|--jobs) need "$@"; jobs=$2; shift 2 ;;
    --threads) need "$@"; threads=$2; shift 2 ;;
    --sshloginfile) need "$@"; sshloginfile=$2; shift 2 ;;
    --joblog) need "$@"; joblog=$2; shift 2 ;;
    --runner) need "$@"; runner=$2; shift 2 ;;
    --no-validate) validate=0; shift ;;
    --dry-run) mode=dry; shift ;;
    --list) mode=list; shift ;;
    --status) mode=status; shift ;;
    -h|--help) usage; exit 0 ;;
    *) die "unknown argument '$1' (see --help)" ;;
  esac
done
[ -n "$out" ] || die "--out SWEEP_DIR is required (see --help)"
[[ "$threads" =~ ^[1-9][0-9]*$ ]] || die "--threads: expected a positive integer, got '$threads'"
if [ -n "$jobs" ] && ! [[ "$jobs" =~ ^[+-]?[0-9]+%?$ ]]; then
  die "-j: expected a number of jobs (or N% of the cores), got '$jobs'"
fi
if [ -n "$sshloginfile" ] && [ ! -r "$sshloginfile" ]; then
  die "--sshloginfile $sshloginfile: cannot read it"
fi
out=$(realpath -m -- "$out")

if [ "$mode" = status ]; then
  exec "$PY" "$HELPER" status "$out"
fi

# The runner must be an absolute path: the runs start in other folders and on other machines.
case "$runner" in /*) ;; *) runner="$(pwd)/$runner" ;; esac
if [ -e "$runner" ]; then runner=$(cd "$(dirname "$runner")" && pwd)/$(basename "$runner"); fi

plan=(plan --out "$out" --strategies "$strategies" --seeds "$seeds" --runner "$runner"
      --threads "$threads" --scripts "$SCRIPTS" --cwd "$(pwd)")
[ -n "$duration" ] && plan+=(--duration "$duration")
[ -n "$config" ] && plan+=(--config "$config")
plan+=("${grid[@]+"${grid[@]}"}" "${sets[@]+"${sets[@]}"}")

[ "$validate" -eq 1 ] && [ "$mode" != dry ] && plan+=(--validate)

case "$mode" in
  dry) exec "$PY" "$HELPER" "${plan[@]}" --dry-run ;;
  list)
    [ -x "$runner" ] || die "runner $runner is not an executable file (build it with scripts/setup.sh, or pass --runner / MMX_RUNNER)"
    "$PY" "$HELPER" "${plan[@]}" --list
    echo "submit with: scripts/sweep_slurm.sh $out   (or sbatch --array=1-N scripts/sweep_slurm.sh $out)" >&2
    exit 0 ;;
esac

[ -x "$runner" ] || die "runner $runner is not an executable file (build it with scripts/setup.sh, or pass --runner / MMX_RUNNER)"
command -v parallel >/dev/null || die "GNU parallel is not installed (apt-get install parallel)"

"$PY" "$HELPER" "${plan[@]}"
total=$(wc -l <"$out/runs.tsv")
todo=$(wc -l <"$out/todo.txt")
skipped=$((total - todo))
joblog=${joblog:-$out/joblog.tsv}
rm -f "$joblog"

interrupted=0
trap 'interrupted=1' INT TERM
if [ "$todo" -gt 0 ]; then
  par=(parallel --joblog "$joblog" --line-buffer --arg-file "$out/todo.txt")
  [ -n "$jobs" ] && par+=(-j "$jobs")
  [ -n "$sshloginfile" ] && par+=(--sshloginfile "$sshloginfile")
  # Done/total and an ETA on a terminal only; logs and CI get the per-run lines alone.
  [ -t 2 ] && par+=(--bar)
  echo "sweep.sh: $todo of $total runs to do ($skipped complete, skipped) in $out" >&2
  "${par[@]}" "$PY" "$HELPER" run-one "$out" {} </dev/null || true
fi
trap - INT TERM

summary=(summarize "$out" --joblog "$joblog" --skipped "$skipped")
[ "$interrupted" -eq 1 ] && summary+=(--interrupted)
exec "$PY" "$HELPER" "${summary[@]}"
