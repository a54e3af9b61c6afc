#!/usr/bin/python3
"""The paper's Fig. 3 from a sweep folder, plus coverage and people found over time.

    /usr/bin/python3 scripts/plot_entropy.py SWEEP_DIR [--out DIR] [--include-incomplete]

Reads every finished run below SWEEP_DIR (a folder with summary.json "complete": true and
entropy.csv; unfinished runs are skipped with a note) and writes, as PNG and PDF, into DIR
(default SWEEP_DIR/plots):

  fig3a_spatial   information gained in the spatial (occupancy) map, bits, over minutes
                  (seconds for runs shorter than 2 min unless --time-unit min)
  fig3b_thermal   information gained in the thermal map
  coverage        surface and thermal coverage (%) over minutes
  people_found    people / heat sources found over minutes
  mean_curves.csv the per-strategy means plotted, on the common time grid

Each run is a thin dotted line at its own samples (not on people_found, where overlapping
staircases hide the means); the bold line is the per-strategy mean.
The mean is taken on a common time grid: from the latest first sample to the earliest last
sample of the strategy's runs (so that every run contributes to every point), at the median
frame period, each run linearly interpolated onto it. MI blue, MI+MI black, CMI+MI red.
Runs of a --grid sweep (folder names seed_NNN__key=value) are plotted per grid variant,
into DIR/<variant>/.

Exit codes: 0 written, 1 cannot write the figures, 2 usage / no finished run / empty
folder, 3 a malformed or unreadable file (named in the message).
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mmx_runs  # noqa: E402
from mmx_runs import COLORS, LABELS, STRATEGIES, InputError  # noqa: E402

import numpy as np  # noqa: E402


def common_grid(curves, step=None):
    """Interpolates curves [(t, y)] onto one grid; returns (grid, values[n_curves, n_grid]).

    The grid runs from max(first t) to min(last t) of the curves with `step` (default: the
    median sample spacing over all curves); each curve is linearly interpolated onto it.
    Samples whose y is NaN are left out of that curve's interpolation. A single-sample curve
    gives a one-point grid.
    """
    if not curves:
        raise ValueError("no curves")
    cleaned = []
    for t, y in curves:
        t = np.asarray(t, dtype=float)
        y = np.asarray(y, dtype=float)
        ok = np.isfinite(y)
        cleaned.append((t, y, ok))
    start = max(t[0] for t, _y, _ok in cleaned)
    end = min(t[-1] for t, _y, _ok in cleaned)
    if end < start:
        raise ValueError(f"the curves do not overlap in time ({start} > {end})")
    if step is None:
        diffs = np.concatenate([np.diff(t) for t, _y, _ok in cleaned])
        step = float(np.median(diffs)) if diffs.size else 1.0
    n = int(np.floor((end - start) / step + 1e-9)) + 1
    # Clamped so that float rounding never puts the last point past a curve's end.
    grid = np.minimum(start + step * np.arange(n), end)
    values = np.full((len(cleaned), n), np.nan)
    for i, (t, y, ok) in enumerate(cleaned):
        if ok.any():
            values[i] = np.interp(grid, t[ok], y[ok], left=np.nan, right=np.nan)
    return grid, values


def mean_curve(curves, step=None):
    """(grid, mean over curves) on the common grid of common_grid()."""
    grid, values = common_grid(curves, step)
    with np.errstate(invalid="ignore"):
        mean = np.nanmean(values, axis=0) if values.size else values
    return grid, mean


def group_runs(runs, root):
    """{variant: {strategy: [Run]}} with runs sorted by seed."""
    groups = {}
    for r in runs:
        v = mmx_runs.variant_of(r.path, root)
        groups.setdefault(v, {}).setdefault(r.strategy, []).append(r)
    for by_strategy in groups.values():
        for rs in by_strategy.values():
            rs.sort(key=lambda r: (r.seed, r.path))
    return groups


def _style():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update({
        "font.size": 9, "axes.titlesize": 10, "axes.labelsize": 9, "legend.fontsize": 8,
        "xtick.labelsize": 8, "ytick.labelsize": 8, "axes.spines.top": False,
        "axes.spines.right": False, "axes.grid": True, "grid.color": "0.88",
        "grid.linewidth": 0.6, "savefig.dpi": 200, "pdf.fonttype": 42,
        "axes.formatter.use_mathtext": True, "axes.formatter.limits": (-3, 4),
    })
    return plt


def _plot_metric(ax, by_strategy, column, scale=1.0, step_plot=False, log=None, unit="min"):
    """Runs + bold mean for one column; returns {strategy: (grid_s, mean)}.

    Runs are dotted lines; a step plot (counts) shows the mean alone, since thirty
    overlapping staircases are unreadable.
    """
    log = log or sys.stderr
    means = {}
    div = 60.0 if unit == "min" else 1.0
    drawstyle = "steps-post" if step_plot else "default"
    t_max = 0.0
    for strategy in STRATEGIES:
        rs = by_strategy.get(strategy, [])
        if not rs:
            continue
        color = COLORS[strategy]
        curves = []
        for r in rs:
            t, y = r.entropy["t"], r.entropy[column] * scale
            curves.append((t, y))
            t_max = max(t_max, t[-1])
            if not step_plot:
                ax.plot(t / div, y, linestyle=(0, (1, 1.5)), linewidth=0.8, color=color,
                        alpha=0.65)
        grid, values = common_grid(curves)
        with np.errstate(invalid="ignore"):
            mean = np.nanmean(values, axis=0)
        longest = max(t[-1] for t, _ in curves)
        if grid[-1] < 0.9 * longest:
            short = min(rs, key=lambda r: r.entropy["t"][-1])
            print(f"note: {LABELS[strategy]} mean of {column} ends at {grid[-1]:.1f} s, the "
                  f"end of the shortest run ({short.path}); the longest goes to "
                  f"{longest:.1f} s", file=log)
        ax.plot(grid / div, mean, linewidth=2.0, color=color, drawstyle=drawstyle,
                label=f"{LABELS[strategy]} (n={len(rs)})" if len(rs) != 10 else LABELS[strategy])
        means[strategy] = (grid, mean)
    ax.set_xlabel(f"Time ({unit})")
    ax.set_xlim(0, t_max / div)
    return means


def _legend(ax, loc="best", runs=True):
    from matplotlib.lines import Line2D

    handles, labels = ax.get_legend_handles_labels()
    if runs:
        handles.append(Line2D([], [], color="0.35", linestyle=(0, (1, 1.5)), linewidth=0.8))
        labels.append("individual runs")
    ax.legend(handles, labels, loc=loc, frameon=False)


def _save(fig, out_dir, stem, written):
    for ext in ("png", "pdf"):
        path = os.path.join(out_dir, f"{stem}.{ext}")
        # No creation date in the PDF: the same runs give the same bytes.
        meta = {"CreationDate": None} if ext == "pdf" else None
        fig.savefig(path, bbox_inches="tight", metadata=meta)
        written.append(path)


def time_unit(by_strategy, unit="auto"):
    """'min' as in the paper, or 's' under `auto` for runs shorter than two minutes."""
    if unit != "auto":
        return unit
    t_max = max(r.entropy["t"][-1] for rs in by_strategy.values() for r in rs)
    return "min" if t_max >= 120.0 else "s"


def plot_group(by_strategy, out_dir, log=None, unit="auto"):
    """Writes the figures and mean_curves.csv of one group into out_dir; returns the paths."""
    log = log or sys.stderr
    unit = time_unit(by_strategy, unit)
    plt = _style()
    os.makedirs(out_dir, exist_ok=True)
    written, all_means = [], {}

    for column, stem, title in (("spatial_gain", "fig3a_spatial", "(a) Spatial map"),
                                ("thermal_gain", "fig3b_thermal", "(b) Thermal map")):
        fig, ax = plt.subplots(figsize=(4.6, 3.3), constrained_layout=True)
        all_means[column] = _plot_metric(ax, by_strategy, column, log=log, unit=unit)
        ax.set_ylabel("Information gained (bits)")
        ax.set_title(title)
        _legend(ax)
        _save(fig, out_dir, stem, written)
        plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(8.0, 3.2), constrained_layout=True, sharey=True)
    for ax, column, title in ((axes[0], "surface_coverage", "Surface coverage"),
                              (axes[1], "thermal_coverage", "Thermal coverage")):
        all_means[column] = _plot_metric(ax, by_strategy, column, scale=100.0, log=log, unit=unit)
        ax.set_title(title)
        ax.set_ylim(0, 100)
    axes[0].set_ylabel("Covered (%)")
    _legend(axes[1])
    _save(fig, out_dir, "coverage", written)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(4.6, 3.3), constrained_layout=True)
    all_means["sources_found"] = _plot_metric(ax, by_strategy, "sources_found", step_plot=True,
                                              log=log, unit=unit)
    n_sources = max((len(r.summary.get("sources", []) or []) for rs in by_strategy.values()
                     for r in rs), default=0)
    if n_sources:
        ax.axhline(n_sources, color="0.5", linestyle="--", linewidth=0.8)
        ax.annotate(f"all {n_sources}", xy=(1.0, n_sources), xycoords=("axes fraction", "data"),
                    xytext=(-2, 3), textcoords="offset points", ha="right", va="bottom",
                    fontsize=8, color="0.4")
        ax.set_ylim(0, n_sources + 0.5)
    ax.yaxis.get_major_locator().set_params(integer=True)
    ax.set_ylabel("People / heat sources found\n(mean over runs)")
    ax.set_title("People found")
    _legend(ax, loc="upper left", runs=False)
    _save(fig, out_dir, "people_found", written)
    plt.close(fig)

    written.append(write_means(all_means, os.path.join(out_dir, "mean_curves.csv")))
    return written


def write_means(all_means, path):
    """mean_curves.csv: strategy,column,t,mean — long format, one row per grid point."""
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write("strategy,column,t,mean\n")
        for column, means in all_means.items():
            for strategy, (grid, mean) in means.items():
                for t, m in zip(grid, mean):
                    f.write(f"{strategy},{column},{t:.6g},{m:.10g}\n")
    os.replace(tmp, path)
    return path


def print_table(by_strategy, variant):
    """The final values per strategy: mean ± std over runs at the end of the common grid."""
    title = f" [{variant}]" if variant else ""
    print(f"final values on the common grid{title} (mean ± std over runs):")
    print(f"  {'strategy':8} {'runs':>4} {'t (s)':>7} {'spatial gain':>22} "
          f"{'thermal gain':>22} {'found':>10}")
    for strategy in STRATEGIES:
        rs = by_strategy.get(strategy, [])
        if not rs:
            continue
        cells = []
        t_end = None
        for column in ("spatial_gain", "thermal_gain", "sources_found"):
            grid, values = common_grid([(r.entropy["t"], r.entropy[column]) for r in rs])
            t_end = grid[-1]
            last = values[:, -1]
            cells.append(f"{np.nanmean(last):.4g} ± {np.nanstd(last):.3g}")
        print(f"  {LABELS[strategy]:8} {len(rs):4d} {t_end:7.1f} {cells[0]:>22} "
              f"{cells[1]:>22} {cells[2]:>10}")


def main(argv=None):
    p = mmx_runs.sweep_parser(__doc__, "SWEEP_DIR/plots")
    p.add_argument("--include-incomplete", action="store_true",
                   help="also plot runs whose summary.json says \"complete\": false")
    p.add_argument("--time-unit", choices=("auto", "min", "s"), default="auto",
                   help="x axis in minutes (as the paper) or seconds; auto: seconds for runs "
                        "shorter than 2 min")
    a = p.parse_args(argv)
    try:
        runs = mmx_runs.load_runs(a.sweep_dir, include_incomplete=a.include_incomplete)
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return e.code
    out = a.out or os.path.join(a.sweep_dir, "plots")
    groups = group_runs(runs, a.sweep_dir)
    try:
        for variant, by_strategy in sorted(groups.items()):
            out_dir = os.path.join(out, variant) if len(groups) > 1 or variant else out
            written = plot_group(by_strategy, out_dir, unit=a.time_unit)
            print_table(by_strategy, variant)
            print(f"wrote {len(written)} files to {out_dir}")
    except OSError as e:
        print(f"error: cannot write the figures: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
