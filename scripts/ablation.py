#!/usr/bin/python3
"""The 2 x 2 ablation: planner term (mi_mi, cmi_mi) x the map's thermal association
(first_occupied, dependent), so that a difference between MI+MI and CMI+MI can be put down
to the planning objective or to the mapping.

    /usr/bin/python3 scripts/ablation.py SWEEP_DIR [--out FILE.md] [--times 120,300,600]
                                         [--boot N] [--seed S]

SWEEP_DIR holds the runs of
    scripts/sweep.sh --strategies mi_mi,cmi_mi --grid map.thermal_association=first_occupied,dependent
(scripts/comparison_sweep.sh makes it). Prints (and with --out writes) a Markdown page: per
metric and time the median of each cell, then each effect as a difference of medians with
its 95 % bootstrap CI, two-sided Mann-Whitney p and Cliff's delta (the statistics of
scripts/compare.py, same seeding):
    planner term at fixed association:  cmi_mi - mi_mi   (first_occupied; dependent)
    association at fixed planner term:  dependent - first_occupied   (mi_mi; cmi_mi)
Exit codes as scripts/compare.py: 0 written, 1 cannot write, 2 usage / missing cells,
3 a malformed file (named).
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare  # noqa: E402
import mmx_runs  # noqa: E402
from mmx_runs import InputError  # noqa: E402

import numpy as np  # noqa: E402

TERMS = ("mi_mi", "cmi_mi")
ASSOCIATIONS = ("first_occupied", "dependent")
METRICS = (("thermal_gain", "thermal gain (bits)", 1.0, 0),
           ("thermal_coverage", "thermal coverage (%)", 100.0, 1),
           ("spatial_gain", "spatial gain (bits)", 1.0, 0),
           ("sources_found", "sources found", 1.0, 1),
           ("first_person_t", "first person found (s; a run without one counts as t)", 1.0, 1))


def cells_of(root):
    """{(term, association): [Run]} of the complete, uncrashed runs."""
    runs, _skipped = mmx_runs.collect_runs(root, log=sys.stderr)
    cells = {}
    for r in runs:
        if r.summary.get("crashed") is True:
            continue
        assoc = r.summary.get("config", {}).get("map", {}).get("thermal_association")
        if r.strategy in TERMS and assoc in ASSOCIATIONS:
            cells.setdefault((r.strategy, assoc), []).append(r)
    missing = [f"{t} x {a}" for t in TERMS for a in ASSOCIATIONS if not cells.get((t, a))]
    if missing:
        raise InputError(f"{root}: no complete runs for " + ", ".join(missing), mmx_runs.EXIT_USAGE)
    return cells


def effect_row(label, xa, xb, n_boot, rng, dec):
    lo, hi = compare.boot_median_diff(xa, xb, n_boot, rng)
    p, _method = compare.mann_whitney(xa, xb)
    d = float(np.median(xa) - np.median(xb))
    return (f"| {label} | {compare.fmt(d, dec)} | [{compare.fmt(lo, dec)}, {compare.fmt(hi, dec)}]"
            f" | {compare.fmt_p(p)} | {compare.cliffs_delta(xa, xb):+.2f} |")


def report(root, times, n_boot, seed):
    cells = cells_of(root)
    n = {k: len(v) for k, v in cells.items()}
    lines = [f"# 2 x 2 ablation: planner term x thermal association ({root})", "",
             "Runs per cell: " + ", ".join(f"{t} x {a}: {n[(t, a)]}" for t in TERMS
                                           for a in ASSOCIATIONS) + ".",
             f"Differences of medians, 95 % percentile bootstrap CI ({n_boot} resamples, seed "
             f"{seed}), two-sided Mann-Whitney U p, Cliff's delta.", ""]
    for metric, label, scale, dec in METRICS:
        for t in times:
            v = {k: np.array([compare.value_at(r, metric, t, scale) for r in rs])
                 for k, rs in cells.items()}
            v = {k: x[np.isfinite(x)] for k, x in v.items()}
            if not all(x.size for x in v.values()):
                continue
            lines += [f"## {label} at {t:g} s", "",
                      "| planner term | first_occupied | dependent |", "| --- | --- | --- |"]
            for term in TERMS:
                lines.append(f"| {term} | " + " | ".join(
                    compare.fmt(float(np.median(v[(term, a)])), dec) for a in ASSOCIATIONS) + " |")
            lines += ["", "| effect | diff | 95 % CI | p | delta |", "| --- | --- | --- | --- | --- |"]
            for a in ASSOCIATIONS:
                lines.append(effect_row(f"planner term (cmi_mi - mi_mi), {a}", v[("cmi_mi", a)],
                                        v[("mi_mi", a)], n_boot,
                                        compare.rng_for(seed, "term", metric, t, a), dec))
            for term in TERMS:
                lines.append(effect_row(f"association (dependent - first_occupied), {term}",
                                        v[(term, "dependent")], v[(term, "first_occupied")],
                                        n_boot, compare.rng_for(seed, "assoc", metric, t, term),
                                        dec))
            lines.append("")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("sweep")
    ap.add_argument("--out")
    ap.add_argument("--times", default="120,300,600")
    ap.add_argument("--boot", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args(argv)
    try:
        text = report(a.sweep, compare.parse_times(a.times), a.boot, a.seed)
    except InputError as e:
        print(f"ablation.py: {e}", file=sys.stderr)
        return e.code
    if a.out:
        try:
            compare.write_atomic(a.out, text + "\n")
        except OSError as e:
            print(f"ablation.py: cannot write {a.out}: {e}", file=sys.stderr)
            return 1
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
