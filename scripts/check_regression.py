#!/usr/bin/python3
"""Checks short fixed-seed entropy curves against golden curves.

    /usr/bin/python3 scripts/check_regression.py --golden tests/golden --runs RUNS_DIR
        [--tolerance COLUMN=ATOL[,RTOL] ...] [--max-lines N]

For every golden curve GOLDEN/<name>.csv (the columns of entropy.csv) the run folder
RUNS_DIR/<name>/ must hold an entropy.csv with the same frames (same number of rows, same
t within 1e-6 s) and, where it has a summary.json, "complete": true. Each checked column
passes at a frame when

    |run - golden| <= atol + rtol * |golden|        (NaN matches only NaN)

with the per-column tolerances below (override or add columns with --tolerance). Golden
columns without a tolerance are listed as not checked; t and frame are the alignment.

Default tolerances. The runner is deterministic (same build, config and seed give
byte-identical CSVs whatever the thread count), so on the blessing machine every difference
is exactly 0. The tolerances only absorb last-digit floating-point differences between
compilers, libm versions and CPUs (printing precision, fused multiply-add); a change of
behaviour moves these curves by far more, and a change of trajectory (a different primitive
chosen) moves them by orders of magnitude more.

    column            atol        rtol     why
    spatial_entropy   1 bit       1e-4     sum over ~1e5 cells of H_b(p)
    thermal_entropy   1 bit       1e-4     sum of Gaussian entropies, may be negative
    spatial_gain      1 bit       1e-3     H(0) - H(t): small early, so mostly atol then
    thermal_gain      1 bit       1e-3
    surface_coverage  1e-3        0        a fraction in [0, 1]: 0.1 percentage points
    thermal_coverage  1e-3        0
    thermal_rmse      0.01 degC   1e-3     empty (NaN) before the first estimate
    sources_found     0           0        a count: exact

Exit codes: 0 every curve within tolerance, 1 a curve departs or a run's output is missing
or malformed, 2 usage error or a golden folder without usable curves.
"""

import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mmx_runs  # noqa: E402
from mmx_runs import InputError  # noqa: E402

import numpy as np  # noqa: E402

DEFAULT_TOLERANCES = {
    "spatial_entropy": (1.0, 1e-4),
    "thermal_entropy": (1.0, 1e-4),
    "spatial_gain": (1.0, 1e-3),
    "thermal_gain": (1.0, 1e-3),
    "surface_coverage": (1e-3, 0.0),
    "thermal_coverage": (1e-3, 0.0),
    "thermal_rmse": (0.01, 1e-3),
    "sources_found": (0.0, 0.0),
}
ALIGN_COLUMNS = ("t", "frame")
T_TOLERANCE = 1e-6


def parse_tolerance(text):
    """'col=ATOL' or 'col=ATOL,RTOL' -> (col, (atol, rtol))."""
    col, sep, rest = text.partition("=")
    parts = rest.split(",")
    try:
        if not sep or not col or len(parts) > 2:
            raise ValueError
        atol = float(parts[0])
        rtol = float(parts[1]) if len(parts) == 2 else 0.0
        if not (atol >= 0 and rtol >= 0 and math.isfinite(atol) and math.isfinite(rtol)):
            raise ValueError
    except ValueError:
        raise InputError(f"--tolerance: expected COLUMN=ATOL[,RTOL] with ATOL, RTOL >= 0, "
                         f"got {text!r}", mmx_runs.EXIT_USAGE)
    return col.strip(), (atol, rtol)


class ColumnResult:
    def __init__(self, column, atol, rtol, t, frame, run, gold):
        self.column, self.atol, self.rtol = column, atol, rtol
        allowed = atol + rtol * np.abs(gold)
        both_nan = np.isnan(run) & np.isnan(gold)
        with np.errstate(invalid="ignore"):
            diff = run - gold
            bad = ~both_nan & ~(np.abs(diff) <= allowed)
        self.t, self.frame, self.run, self.gold = t, frame, run, gold
        self.diff, self.allowed, self.bad = diff, allowed, bad
        self.n = run.size

    @property
    def ok(self):
        return not self.bad.any()

    def _describe(self, i):
        run, gold = self.run[i], self.gold[i]
        if math.isnan(run) or math.isnan(gold):
            delta = "one of them is NaN"
        else:
            delta = f"diff {self.diff[i]:+.6g} (allowed {self.allowed[i]:.3g})"
        return (f"t={self.t[i]:.3f} s (frame {int(self.frame[i])}): run {run:.10g}, "
                f"golden {gold:.10g}, {delta}")

    def report(self):
        idx = np.flatnonzero(self.bad)
        with np.errstate(invalid="ignore", divide="ignore"):
            ratio = np.where(np.isnan(self.diff), np.inf,
                             np.abs(self.diff) / np.maximum(self.allowed, 1e-300))
        worst = int(idx[np.argmax(ratio[idx])])
        lines = [f"{self.column}: {idx.size} of {self.n} frames outside "
                 f"|run - golden| <= {self.atol:g} + {self.rtol:g}*|golden|",
                 f"    first at {self._describe(int(idx[0]))}"]
        if worst != idx[0]:
            lines.append(f"    worst at {self._describe(worst)}")
        return lines


def compare(golden_path, run_dir, tolerances):
    """Returns (ok, [report lines]) for one golden curve against one run folder."""
    try:
        gold = mmx_runs.read_csv(golden_path, ALIGN_COLUMNS)
        mmx_runs.check_time_column(golden_path, gold)
    except InputError as e:
        raise InputError(f"golden curve: {e}", mmx_runs.EXIT_USAGE)
    entropy_path = os.path.join(run_dir, "entropy.csv")
    if not os.path.isfile(entropy_path):
        return False, [f"no run output {entropy_path}"]
    if os.path.exists(os.path.join(run_dir, "summary.json")):
        try:
            summary = mmx_runs.read_summary(run_dir)
        except InputError as e:
            return False, [str(e)]
        if not summary["complete"]:
            return False, [f"{run_dir}/summary.json says \"complete\": false (unfinished run)"]
        name = os.path.splitext(os.path.basename(golden_path))[0]
        if name in mmx_runs.STRATEGIES and summary["strategy"] != name:
            return False, [f"{run_dir}/summary.json: strategy {summary['strategy']!r}, but the "
                           f"golden curve is {name!r}'s"]
    try:
        run = mmx_runs.read_csv(entropy_path, ALIGN_COLUMNS)
        mmx_runs.check_time_column(entropy_path, run)
    except InputError as e:
        return False, [str(e)]

    lines, ok = [], True
    n_gold, n_run = gold["t"].size, run["t"].size
    n = min(n_gold, n_run)
    if n_gold != n_run:
        ok = False
        lines.append(f"frames: run has {n_run} (t {run['t'][0]:.3f}..{run['t'][-1]:.3f} s), "
                     f"golden has {n_gold} (t {gold['t'][0]:.3f}..{gold['t'][-1]:.3f} s); "
                     f"comparing the first {n}")
    dt = np.abs(run["t"][:n] - gold["t"][:n])
    if np.any(dt > T_TOLERANCE):
        i = int(np.flatnonzero(dt > T_TOLERANCE)[0])
        lines.append(f"t: frame times differ from row {i + 2}: run t={run['t'][i]:.6f} s, "
                     f"golden t={gold['t'][i]:.6f} s (the frame rate or start changed); "
                     f"values are compared row by row")
        ok = False
    checked, unchecked = [], []
    for column in gold:
        if column in ALIGN_COLUMNS:
            continue
        if column not in tolerances:
            unchecked.append(column)
            continue
        if column not in run:
            lines.append(f"{column}: in the golden curve but not in the run's entropy.csv")
            ok = False
            continue
        atol, rtol = tolerances[column]
        res = ColumnResult(column, atol, rtol, gold["t"][:n], gold["frame"][:n],
                           run[column][:n], gold[column][:n])
        checked.append(column)
        if not res.ok:
            ok = False
            lines.extend(res.report())
    missing = [c for c in tolerances if c not in gold]
    summary = f"{n} frames, {len(checked)} columns checked"
    if unchecked:
        summary += f"; not checked (no tolerance): {', '.join(unchecked)}"
    if missing:
        summary += f"; not in the golden curve: {', '.join(missing)}"
    return ok, [summary] + lines


def main(argv=None):
    p = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        epilog="Tolerances and exit codes: see the top of this file or tests/golden/README.md.")
    p.add_argument("--golden", required=True, help="folder of golden curves <name>.csv")
    p.add_argument("--runs", required=True, help="folder of run folders <name>/entropy.csv")
    p.add_argument("--tolerance", action="append", default=[], metavar="COLUMN=ATOL[,RTOL]",
                   help="override or add a column's tolerance (repeatable)")
    a = p.parse_args(argv)
    try:
        tolerances = dict(DEFAULT_TOLERANCES)
        for text in a.tolerance:
            col, tol = parse_tolerance(text)
            tolerances[col] = tol
        if not os.path.isdir(a.golden):
            raise InputError(f"--golden {a.golden}: not a folder", mmx_runs.EXIT_USAGE)
        if not os.path.isdir(a.runs):
            raise InputError(f"--runs {a.runs}: not a folder", mmx_runs.EXIT_USAGE)
        names = sorted(f[:-4] for f in os.listdir(a.golden) if f.endswith(".csv"))
        if not names:
            raise InputError(f"--golden {a.golden}: no golden curves (*.csv); make them with "
                             f"scripts/bless_golden.sh", mmx_runs.EXIT_USAGE)
        print(f"regression check: golden {a.golden}, runs {a.runs}")
        failed = []
        width = max(len(n) for n in names)
        for name in names:
            ok, lines = compare(os.path.join(a.golden, name + ".csv"),
                                os.path.join(a.runs, name), tolerances)
            print(f"  {name:{width}}  {'PASS' if ok else 'FAIL'}  {lines[0]}")
            for line in lines[1:]:
                print(f"  {'':{width}}        {line}")
            if not ok:
                failed.append(name)
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return e.code
    if failed:
        print(f"result: FAIL: {len(failed)} of {len(names)} curves depart: {', '.join(failed)}")
        return 1
    print(f"result: PASS: {len(names)} curves within tolerance")
    return 0


if __name__ == "__main__":
    sys.exit(main())
