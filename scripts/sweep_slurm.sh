#!/usr/bin/env bash
#SBATCH --job-name=mmexplore
#SBATCH --cpus-per-task=1
#SBATCH --mem=4G
#SBATCH --time=02:00:00
#SBATCH --output=slurm-%A_%a.out
# The sweep of scripts/sweep.sh on a Slurm cluster: one array task per run of the same run
# list (SWEEP_DIR/runs.tsv), with the same skip rule (a complete run is skipped, an
# unfinished one re-run with --force) and the same logs (SWEEP_DIR/logs/<run>.log).
#
#   scripts/sweep.sh --list --out SWEEP_DIR [--strategies ..] [--seeds ..] [--grid ..] ...
#   scripts/sweep_slurm.sh SWEEP_DIR [SBATCH_OPTION ...]
#       submits one array task per run that is not complete yet (sbatch --array=LIST), the
#       SBATCH_OPTIONs (e.g. --partition=cpu --time=04:00:00) passed on to sbatch; with
#       MMX_ARRAY_LIMIT=K at most K tasks run at once (--array=LIST%K);
#   inside a task (SLURM_ARRAY_TASK_ID set) it runs line SLURM_ARRAY_TASK_ID of runs.tsv.
#
# SWEEP_DIR, the build and these scripts must be on a file system every node sees, at the
# same paths (sweep.sh records them in SWEEP_DIR/sweep.env; Slurm runs a copy of this file
# from its spool folder, so nothing is found relative to it).
# OMP_NUM_THREADS of a run is SLURM_CPUS_PER_TASK (default 1 above).
# Afterwards: scripts/sweep.sh --status --out SWEEP_DIR says what is complete.
set -euo pipefail

die() { echo "sweep_slurm.sh: $*" >&2; exit 2; }
[ $# -ge 1 ] || die "usage: sweep_slurm.sh SWEEP_DIR [SBATCH_OPTION ...] (see the comment at its top)"
sweep=$1
shift
[ -f "$sweep/runs.tsv" ] || die "$sweep/runs.tsv not found: make it with scripts/sweep.sh --list --out $sweep ..."
[ -f "$sweep/sweep.env" ] || die "$sweep/sweep.env not found: make it with scripts/sweep.sh --list --out $sweep ..."
sweep=$(cd "$sweep" && pwd)
MMX_SCRIPTS="" MMX_RUNNER="" MMX_CWD="" MMX_THREADS=""
# shellcheck source=/dev/null
. "$sweep/sweep.env"
helper="$MMX_SCRIPTS/mmx_runs.py"
[ -f "$helper" ] || die "$helper not found (MMX_SCRIPTS in $sweep/sweep.env)"

if [ -n "${SLURM_ARRAY_TASK_ID:-}" ]; then
  # One run. run-one skips it if it is already complete and passes SIGTERM (scancel, time
  # limit) on to the runner, which then writes "complete": false.
  exec /usr/bin/python3 "$helper" run-one "$sweep" "$SLURM_ARRAY_TASK_ID" \
    --threads "${SLURM_CPUS_PER_TASK:-${MMX_THREADS:-1}}"
fi

# Submission: the array holds the runs that are not complete now.
[ -x "$MMX_RUNNER" ] || die "runner $MMX_RUNNER is not an executable file (MMX_RUNNER in $sweep/sweep.env)"
indices=$(/usr/bin/python3 - "$helper" "$sweep" <<'EOF'
import importlib.util, os, sys
spec = importlib.util.spec_from_file_location("mmx_runs", sys.argv[1])
m = importlib.util.module_from_spec(spec)
spec.loader.exec_module(m)
runs = m.read_run_list(sys.argv[2])
todo = [i for i, (name, _a) in enumerate(runs, 1)
        if m.run_status(os.path.join(sys.argv[2], name)) != "complete"]
print(m.compress_indices(todo))
EOF
)
total=$(grep -c . "$sweep/runs.tsv")
if [ -z "$indices" ]; then
  echo "sweep_slurm.sh: all $total runs of $sweep are complete; nothing to submit"
  exit 0
fi
array=$indices
[ -n "${MMX_ARRAY_LIMIT:-}" ] && array="$array%$MMX_ARRAY_LIMIT"
command -v sbatch >/dev/null || die "sbatch not found; on the cluster run: sbatch --array=$array $* $0 $sweep"
echo "sweep_slurm.sh: submitting --array=$array ($total runs in $sweep/runs.tsv)"
self=$(cd "$(dirname "$0")" && pwd)/$(basename "$0")
exec sbatch --array="$array" --chdir="$MMX_CWD" "$@" "$self" "$sweep"
