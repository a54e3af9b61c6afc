#!/usr/bin/python3
"""A sweep as one self-contained web page: provenance, plots with bands, statistics, every run.

    /usr/bin/python3 scripts/report.py SWEEP_DIR --out DIR [--title TEXT] [--no-trajectories]

Writes DIR/index.html with every figure embedded (base64 PNG: no network, no files beside it;
the page opens from a mail attachment as well as from the folder). Links of the run table
point at each run's files, relative to DIR, so keep DIR next to the sweep (the default
SWEEP_DIR/report) for them to work.

The page holds:
  * provenance: git revision(s) and version of the runner, the config (resolved, from
    summary.json), the seeds per strategy, the machine(s) (sweep logs) and this report's;
  * Fig. 3-style information gained over time, coverage and people found: per strategy the
    mean over runs with a 95 % confidence band of the mean (t quantiles), runs thin;
  * Fig. 4-style trajectories when the runs hold trajectory.csv (scripts/plot_trajectories.py),
    else the sweep's own fig4_trajectories.png if there is one;
  * the statistics table (one per grid variant of a --grid sweep, as are the curves): per
    strategy and metric the median and the interquartile range
    over runs of the final values, followed by scripts/compare.py's Markdown (bootstrap
    CIs, Mann-Whitney p, Cliff's delta, the paper's claims) when that script exists;
  * every run: strategy, seed, complete, crashed, recoveries / minimum clearance / pinned
    seconds when summary.json has them, gains, coverage, people found with times, realtime
    factor, links to the run's files; failed or incomplete runs first.

Progress goes to stderr, one line per step. Exit codes: 0 written, 1 cannot write, 2 usage /
no run, 3 a malformed file (named).
"""

import argparse
import base64
import datetime
import glob
import html
import io
import json
import os
import platform
import socket
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mmx_runs  # noqa: E402
from mmx_runs import COLORS, LABELS, STRATEGIES, InputError  # noqa: E402

import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)

# Two-sided 95 % t quantiles by degrees of freedom (1..30); 1.96 beyond.
_T95 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179,
        2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
        2.060, 2.056, 2.052, 2.048, 2.045, 2.042]

# The final metrics of the statistics and run tables: (key, label, scale, decimals).
METRICS = (("spatial_gain", "spatial gain (bits)", 1.0, 0),
           ("thermal_gain", "thermal gain (bits)", 1.0, 0),
           ("surface_coverage", "surface coverage (%)", 100.0, 1),
           ("thermal_coverage", "thermal coverage (%)", 100.0, 1),
           ("sources_found", "people found", 1.0, 1),
           ("all_found_t", "time to find all people (s; runs that did)", 1.0, 0),
           ("realtime_factor", "realtime factor", 1.0, 1))


class Progress:
    """Numbered step lines on stderr: 'report: [2/6] plots ...' with the seconds taken."""

    def __init__(self, steps, stream=None):
        self.steps, self.k, self.t0 = steps, 0, time.time()
        self.stream = stream or sys.stderr

    def step(self, what):
        self.k += 1
        print(f"report: [{self.k}/{self.steps}] {what} ({time.time() - self.t0:.1f} s)",
              file=self.stream, flush=True)


def t95(n):
    return _T95[n - 2] if 2 <= n <= 31 else 1.96


# ---------------------------------------------------------------------------------------
# Runs

class RunRow:
    """One run folder, finished or not, with what the tables show."""

    def __init__(self, path, root):
        self.path = path
        self.name = os.path.relpath(path, root)
        self.summary, self.entropy, self.error = None, None, None
        try:
            self.summary = mmx_runs.read_summary(path)
        except InputError as e:
            self.error = str(e)
        try:
            self.entropy = mmx_runs.read_entropy(path)
        except InputError as e:
            self.error = self.error or str(e)
        s = self.summary or {}
        parts = self.name.replace(os.sep, "/").split("/")
        self.strategy = s.get("strategy", parts[0] if parts[0] in STRATEGIES else "?")
        seed = s.get("seed")
        if seed is None and len(parts) > 1 and parts[-1].startswith("seed_"):
            try:
                seed = int(parts[-1][5:].split("__")[0])
            except ValueError:
                seed = None
        self.seed = seed
        self.complete = s.get("complete") is True
        self.crashed = s.get("crashed") is True
        self.variant = mmx_runs.variant_of(path, root)

    @property
    def ok(self):
        return self.complete and not self.crashed and self.error is None

    def final(self, key):
        """A final metric: summary.json's "final" / top level, else entropy.csv's last row."""
        s = self.summary or {}
        if key == "all_found_t":
            times = [t for _n, _k, _p, t in self.sources()]
            return max(times) if times and all(t is not None for t in times) else None
        if key == "realtime_factor":
            v = s.get("realtime_factor")
            return float(v) if isinstance(v, (int, float)) else None
        v = (s.get("final") or {}).get(key)
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            return float(v)
        if self.entropy is not None and key in self.entropy and self.entropy[key].size:
            x = self.entropy[key][-1]
            return float(x) if np.isfinite(x) else None
        return None

    def sources(self):
        try:
            return mmx_runs.summary_sources(self.summary or {}, os.path.join(self.path,
                                                                              "summary.json"))
        except InputError:
            return []

    def modes(self):
        """Planning steps per mode from plans.csv's `mode` column ({} when it has none)."""
        import csv

        path = os.path.join(self.path, "plans.csv")
        if not os.path.isfile(path):
            return {}
        counts = {}
        try:
            with open(path, "r", encoding="utf-8", newline="") as f:
                for row in csv.DictReader(f):
                    if "mode" not in row:
                        return {}
                    counts[row["mode"]] = counts.get(row["mode"], 0) + 1
        except (OSError, csv.Error, UnicodeDecodeError):
            return {}
        return counts

    def files(self):
        return sorted(f for f in os.listdir(self.path)
                      if os.path.isfile(os.path.join(self.path, f)) and ".tmp." not in f)


def load_rows(root):
    dirs = mmx_runs.find_run_dirs(root)
    if not dirs:
        raise InputError(f"{root}: no run folders (no entropy.csv or summary.json below it)",
                         mmx_runs.EXIT_USAGE)
    rows = [RunRow(d, root) for d in dirs]
    order = {s: i for i, s in enumerate(STRATEGIES)}
    # Failed or incomplete first, then by strategy and seed.
    rows.sort(key=lambda r: (r.ok, r.variant, order.get(r.strategy, 9),
                             r.seed if r.seed is not None else -1, r.name))
    return rows


# ---------------------------------------------------------------------------------------
# Figures

def _png(fig):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    return base64.b64encode(buf.getvalue()).decode("ascii")


def band_figures(rows, unit="auto", variant=""):
    """[(title, base64 png)]: mean and 95 % CI band per strategy for each metric over time."""
    import plot_entropy

    plt = plot_entropy._style()
    by_strategy = {}
    for r in rows:
        if r.complete and r.entropy is not None:
            by_strategy.setdefault(r.strategy, []).append(r)
    if not by_strategy:
        return []
    t_max = max(r.entropy["t"][-1] for rs in by_strategy.values() for r in rs)
    unit = ("min" if t_max >= 120 else "s") if unit == "auto" else unit
    div = 60.0 if unit == "min" else 1.0
    out = []
    panels = (("spatial_gain", "Information gained, spatial map (bits)", 1.0, "fig3a"),
              ("thermal_gain", "Information gained, thermal map (bits)", 1.0, "fig3b"),
              ("surface_coverage", "Surface coverage (%)", 100.0, "coverage"),
              ("thermal_coverage", "Thermal coverage (%)", 100.0, "coverage"),
              ("sources_found", "People / heat sources found", 1.0, "people"))
    for column, title, scale, _stem in panels:
        fig, ax = plt.subplots(figsize=(5.2, 3.4), constrained_layout=True)
        for strategy in STRATEGIES:
            rs = by_strategy.get(strategy)
            if not rs:
                continue
            color = COLORS[strategy]
            for r in rs:
                ax.plot(r.entropy["t"] / div, r.entropy[column] * scale, color=color,
                        linewidth=0.4, alpha=0.25)
            grid, values = plot_entropy.common_grid(
                [(r.entropy["t"], r.entropy[column]) for r in rs])
            values = values * scale
            with np.errstate(invalid="ignore"):
                mean = np.nanmean(values, axis=0)
                n = np.sum(np.isfinite(values), axis=0)
                sd = np.nanstd(values, axis=0, ddof=1) if len(rs) > 1 else np.zeros_like(mean)
            half = np.array([t95(int(k)) for k in n]) * sd / np.sqrt(np.maximum(n, 1))
            ax.fill_between(grid / div, mean - half, mean + half, color=color, alpha=0.18,
                            linewidth=0)
            ax.plot(grid / div, mean, color=color, linewidth=1.8,
                    label=f"{LABELS[strategy]} (n={len(rs)})")
        ax.set_xlabel(f"Time ({unit})")
        ax.set_title(title)
        ax.legend(loc="lower right" if column != "sources_found" else "upper left")
        where = f" [{variant}]" if variant else ""
        out.append((f"{title}{where}: mean over runs, band = 95 % CI of the mean", _png(fig)))
        plt.close(fig)
    return out


def trajectory_figure(rows, root, work_dir):
    """Fig. 4 as (caption, base64) or None: plot_trajectories.py on the runs with a
    trajectory.csv, else the sweep's own fig4_trajectories.png."""
    with_traj = [r for r in rows if r.complete and
                 os.path.exists(os.path.join(r.path, "trajectory.csv"))]
    if with_traj:
        cmd = [sys.executable, os.path.join(HERE, "plot_trajectories.py"), root,
               "--out", work_dir]
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        pngs = sorted(glob.glob(os.path.join(work_dir, "**", "fig4_trajectories.png"),
                                recursive=True))
        if p.returncode == 0 and pngs:
            with open(pngs[0], "rb") as f:
                return ("Fig. 4: trajectories (scripts/plot_trajectories.py)",
                        base64.b64encode(f.read()).decode("ascii"))
        print(f"report: note: no trajectory figure ({p.stderr.strip()[-300:]})",
              file=sys.stderr)
    for cand in (os.path.join(root, "fig4_trajectories.png"),
                 os.path.join(os.path.dirname(os.path.normpath(root)), "fig4_trajectories.png")):
        if os.path.isfile(cand):
            with open(cand, "rb") as f:
                return (f"Fig. 4: trajectories ({os.path.relpath(cand, root)}, as committed "
                        f"with the sweep: its runs hold no trajectory.csv)",
                        base64.b64encode(f.read()).decode("ascii"))
    return None


# ---------------------------------------------------------------------------------------
# Tables

def fmt(v, decimals=1, dash="–"):
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return dash
    return f"{v:,.{decimals}f}"


def stats_table(rows, table_id="stats"):
    """HTML: per metric and strategy, median [Q1, Q3] (n) of the final values of the
    complete runs."""
    head = "".join(f"<th>{html.escape(LABELS[s])}</th>" for s in STRATEGIES
                   if any(r.strategy == s for r in rows))
    present = [s for s in STRATEGIES if any(r.strategy == s for r in rows)]
    body = []
    for key, label, scale, dec in METRICS:
        cells = []
        for s in present:
            vals = [r.final(key) for r in rows if r.strategy == s and r.complete]
            vals = np.array([v * scale for v in vals if v is not None])
            if vals.size == 0:
                cells.append("<td>–</td>")
                continue
            q1, med, q3 = np.percentile(vals, [25, 50, 75])
            cells.append(f"<td><b>{fmt(med, dec)}</b> <span class=iqr>[{fmt(q1, dec)}, "
                         f"{fmt(q3, dec)}]</span> <span class=n>n={vals.size}</span></td>")
        body.append(f"<tr><th class=metric>{html.escape(label)}</th>{''.join(cells)}</tr>")
    return (f"<table id='{html.escape(table_id)}' class=stats><thead><tr><th>final value</th>{head}</tr></thead>"
            f"<tbody>{''.join(body)}</tbody></table>")


def compare_section(root):
    """scripts/compare.py's output on the sweep, if that script exists; else None."""
    script = os.path.join(HERE, "compare.py")
    if not os.path.isfile(script):
        return None
    # Its files (figures, CSV, JSON) go to a temporary folder: the page takes only the
    # Markdown on stdout, and the sweep folder (the committed results, too) stays as it was.
    with tempfile.TemporaryDirectory() as out:
        p = subprocess.run([sys.executable, script, root, "--out", out], stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True)
    text = p.stdout if p.returncode == 0 else f"compare.py failed ({p.returncode}):\n{p.stderr}"
    return (f"<h3>Comparison of the strategies (scripts/compare.py)</h3>"
            f"<pre class=compare>{html.escape(text)}</pre>")


def _extra(summary, key):
    """Keys other work adds to summary.json (recoveries, min_clearance, pinned_seconds), shown
    when present: numbers as they are, a dict as its total, anything else as JSON."""
    if key not in summary:
        return None
    v = summary[key]
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (int, float)):
        return fmt(float(v), 0 if isinstance(v, int) else 2)
    if isinstance(v, dict) and all(isinstance(x, (int, float)) for x in v.values()):
        parts = ", ".join(f"{k} {x:g}" for k, x in v.items())
        return f"{sum(v.values()):g} ({parts})"
    return json.dumps(v)


def run_table(rows, out_dir):
    extras = [k for k in ("recoveries", "min_clearance", "pinned_seconds")
              if any(k in (r.summary or {}) for r in rows)]
    modes = {r.name: r.modes() for r in rows}
    with_modes = any(modes.values())
    head = ["run", "strategy", "seed", "complete", "crashed"] + extras + (
        ["plans by mode"] if with_modes else []) + [
        "spatial gain", "thermal gain", "surface cov. %", "thermal cov. %", "people found",
        "realtime ×", "files"]
    body = []
    for r in rows:
        s = r.summary or {}
        status = "ok" if r.ok else "bad"
        link = os.path.relpath(r.path, out_dir)
        found = []
        for name, _kind, _pos, t in r.sources():
            found.append(f"{html.escape(name)} <span class=t>{fmt(t, 0)} s</span>" if t is not None
                         else f"<span class=missed>{html.escape(name)} –</span>")
        crash = html.escape(str(s.get("crash", ""))) if r.crashed else ""
        cells = [
            f"<a href='{html.escape(link)}/'>{html.escape(r.name)}</a>"
            + (f"<div class=err>{html.escape(r.error)}</div>" if r.error else ""),
            html.escape(LABELS.get(r.strategy, r.strategy)),
            "–" if r.seed is None else str(r.seed),
            "yes" if r.complete else "<b class=no>no</b>",
            f"<b class=no title='{crash}'>yes</b>" if r.crashed else "no",
        ]
        cells += [html.escape(_extra(s, k) or "–") for k in extras]
        if with_modes:
            cells.append("<br>".join(f"{html.escape(m)} {n}" for m, n in
                                     sorted(modes[r.name].items())) or "–")
        cells += [fmt(r.final("spatial_gain"), 0), fmt(r.final("thermal_gain"), 0),
                  fmt(None if r.final("surface_coverage") is None
                      else 100 * r.final("surface_coverage"), 1),
                  fmt(None if r.final("thermal_coverage") is None
                      else 100 * r.final("thermal_coverage"), 1),
                  "<br>".join(found) or "–", fmt(r.final("realtime_factor"), 1),
                  " ".join(f"<a href='{html.escape(link)}/{html.escape(f)}'>{html.escape(f)}</a>"
                           for f in r.files())]
        body.append(f"<tr class={status}>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    return (f"<table id=runs class=runs><thead><tr>{''.join(f'<th>{h}</th>' for h in head)}"
            f"</tr></thead><tbody>{''.join(body)}</tbody></table>")


# ---------------------------------------------------------------------------------------
# Provenance

def provenance(rows, root):
    summaries = [r.summary for r in rows if r.summary]
    gits = sorted({str(s.get("git", "?")) for s in summaries})
    versions = sorted({str(s.get("version", "?")) for s in summaries})
    seeds = {}
    for r in rows:
        if r.seed is not None:
            seeds.setdefault(r.strategy, set()).add(r.seed)
    hosts = set()
    for log in glob.glob(os.path.join(root, "logs", "**", "*.log"), recursive=True):
        try:
            with open(log, "r", encoding="utf-8", errors="replace") as f:
                first = f.readline()
        except OSError:
            continue
        if " on " in first:
            hosts.add(first.split(" on ", 1)[1].split(" in ")[0].strip())
    config = next((s.get("config") for s in summaries if isinstance(s.get("config"), dict)), None)
    differs = sum(1 for s in summaries if isinstance(s.get("config"), dict) and
                  _shared_config(s["config"]) != _shared_config(config)) if config else 0
    sweep_env = os.path.join(root, "sweep.env")
    items = [
        ("runner git revision", ", ".join(gits) or "–"),
        ("runner version", ", ".join(versions) or "–"),
        ("runs", f"{len(rows)} ({sum(r.ok for r in rows)} complete without crash)"),
        ("seeds", "; ".join(f"{LABELS.get(k, k)}: {_ranges(sorted(v))}"
                            for k, v in sorted(seeds.items(),
                                               key=lambda kv: STRATEGIES.index(kv[0])
                                               if kv[0] in STRATEGIES else 9))),
        ("machines (sweep logs)", ", ".join(sorted(hosts)) or "– (no logs/ in the sweep)"),
        ("report made", f"{datetime.datetime.now().astimezone():%Y-%m-%d %H:%M %Z} on "
                        f"{socket.gethostname()} ({platform.platform()}, "
                        f"{os.cpu_count()} CPUs), report.py at git {_git_head()}"),
    ]
    if differs:
        items.append(("config", f"{differs} run(s) have a config differing from the first's "
                                f"beyond seed and strategy (a --grid sweep?)"))
    dl = "".join(f"<dt>{html.escape(k)}</dt><dd>{html.escape(v)}</dd>" for k, v in items)
    extra = ""
    if os.path.isfile(sweep_env):
        with open(sweep_env, "r", encoding="utf-8", errors="replace") as f:
            extra += f"<details><summary>sweep.env</summary><pre>{html.escape(f.read())}</pre></details>"
    if config is not None:
        extra += ("<details><summary>configuration (resolved, from the first run's "
                  f"summary.json)</summary><pre>{html.escape(json.dumps(config, indent=2))}</pre>"
                  "</details>")
    return f"<dl class=prov>{dl}</dl>{extra}"


def _shared_config(config):
    """The config without what differs by design between the runs of a sweep (seed,
    strategy)."""
    c = json.loads(json.dumps(config))
    for section, key in (("run", "seed"), ("planner", "strategy")):
        if isinstance(c.get(section), dict):
            c[section].pop(key, None)
    c.pop("seed", None)
    return c


def _ranges(values):
    out, start, prev = [], None, None
    for v in values:
        if start is None:
            start = prev = v
        elif v == prev + 1:
            prev = v
        else:
            out.append(f"{start}" if start == prev else f"{start}–{prev}")
            start = prev = v
    if start is not None:
        out.append(f"{start}" if start == prev else f"{start}–{prev}")
    return ", ".join(out)


def _git_head():
    try:
        p = subprocess.run(["git", "-C", REPO, "describe", "--always", "--dirty", "--abbrev=10"],
                           stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, timeout=10)
        return p.stdout.strip() or "unknown"
    except (OSError, subprocess.TimeoutExpired):
        return "unknown"


CSS = """
body{font:14px/1.45 system-ui,-apple-system,'Segoe UI',sans-serif;margin:0;color:#1d232b;background:#f6f7f9}
header{background:#1d2b3a;color:#fff;padding:18px 28px}header h1{margin:0;font-size:22px}
header p{margin:4px 0 0;color:#b9c6d4}main{padding:8px 28px 40px;max-width:1500px}
section{background:#fff;border:1px solid #dde2e8;border-radius:8px;padding:14px 18px;margin:16px 0}
h2{font-size:17px;margin:0 0 10px}.cards{display:flex;gap:12px;flex-wrap:wrap}
.card{background:#fff;border:1px solid #dde2e8;border-radius:8px;padding:10px 16px;min-width:130px}
.card b{display:block;font-size:24px}.card.bad b{color:#c0262d}
.figs{display:grid;grid-template-columns:repeat(auto-fill,minmax(440px,1fr));gap:12px}
figure{margin:0}figure.wide{grid-column:1/-1}figure img{width:100%;border:1px solid #eef0f3}figcaption{font-size:12px;color:#5b6673}
table{border-collapse:collapse;font-size:13px}th,td{border-bottom:1px solid #e6e9ee;padding:4px 8px;
text-align:right;vertical-align:top}th{background:#f0f2f5;position:sticky;top:0}td:first-child,th.metric{text-align:left}
tr.bad{background:#fff1f1}.no{color:#c0262d}.iqr,.n,.t{color:#6b7480;font-size:12px}.missed{color:#a0a7b0}
.err{color:#c0262d;font-size:12px;max-width:420px;white-space:normal}dl.prov{display:grid;grid-template-columns:max-content 1fr;gap:3px 14px}
dt{color:#5b6673}dd{margin:0}pre{background:#f6f7f9;padding:8px;overflow:auto;max-height:420px;font-size:12px}
td a{color:#1f5fbf;text-decoration:none}td:last-child{text-align:left;font-size:12px}
"""


def render(root, out_dir, title=None, trajectories=True, log=None):
    log = log or sys.stderr
    prog = Progress(6, log)
    prog.step(f"reading the runs below {root}")
    rows = load_rows(root)
    n_bad = sum(not r.ok for r in rows)
    prog.step(f"{len(rows)} run folder(s), {n_bad} failed or incomplete; plotting the curves")
    # A --grid sweep: each grid variant (folder suffix __key=value) on its own.
    variants = sorted({r.variant for r in rows})
    figs = [f for v in variants for f in band_figures([r for r in rows if r.variant == v],
                                                      variant=v)]
    prog.step("trajectory figure")
    work = os.path.join(out_dir, ".work")
    os.makedirs(work, exist_ok=True)
    traj = trajectory_figure(rows, root, work) if trajectories else None
    if traj:
        figs.append(traj)
    prog.step("statistics and run tables")
    stats = "".join(
        (f"<h3>{html.escape(v)}</h3>" if v else "") + stats_table([r for r in rows if r.variant == v],
                      "stats" + (f"-{k}" if v else ""))
        for k, v in enumerate(variants)) + (compare_section(root) or "")
    runs_html = run_table(rows, out_dir)
    prog.step("provenance")
    prov = provenance(rows, root)
    title = title or f"Sweep {os.path.basename(os.path.normpath(root))}"
    n_crashed = sum(r.crashed for r in rows)
    n_incomplete = sum(not r.complete for r in rows)
    cards = (f"<div class=cards><div class=card>runs<b>{len(rows)}</b></div>"
             f"<div class='card{' bad' if n_incomplete else ''}'>incomplete<b>{n_incomplete}</b></div>"
             f"<div class='card{' bad' if n_crashed else ''}'>crashed<b>{n_crashed}</b></div>"
             f"<div class=card>strategies<b>{len({r.strategy for r in rows})}</b></div></div>")
    fig_html = "".join(f"<figure{' class=wide' if c.startswith('Fig. 4') else ''}><img alt='{html.escape(c)}' src='data:image/png;base64,{b}'>"
                       f"<figcaption>{html.escape(c)}</figcaption></figure>" for c, b in figs)
    page = f"""<!DOCTYPE html>
<html lang=en><head><meta charset=utf-8><meta name=viewport content="width=device-width">
<title>{html.escape(title)}</title><style>{CSS}</style></head><body>
<header><h1>{html.escape(title)}</h1><p>{html.escape(os.path.normpath(root))} — mmexplore sweep report</p></header>
<main>{cards}
<section id=provenance><h2>Provenance</h2>{prov}</section>
<section id=plots><h2>Curves</h2><div class=figs>{fig_html or '<p>no complete run with entropy.csv</p>'}</div></section>
<section id=statistics><h2>Statistics of the final values (median [Q1, Q3] over complete runs)</h2>{stats}</section>
<section id=allruns><h2>Every run (failed or incomplete first)</h2>{runs_html}</section>
</main></body></html>
"""
    prog.step(f"writing {os.path.join(out_dir, 'index.html')}")
    path = os.path.join(out_dir, "index.html")
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(page)
    os.replace(tmp, path)
    for f in glob.glob(os.path.join(work, "**", "*"), recursive=True)[::-1]:
        (os.rmdir if os.path.isdir(f) else os.remove)(f)
    os.rmdir(work)
    return path


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("sweep_dir", help="a sweep folder (or any folder holding run folders)")
    p.add_argument("--out", help="where to write index.html (default: SWEEP_DIR/report)")
    p.add_argument("--title", help="the page title (default: the sweep folder's name)")
    p.add_argument("--no-trajectories", action="store_true",
                   help="skip the trajectory figure (the slowest step)")
    a = p.parse_args(argv)
    out = a.out or os.path.join(a.sweep_dir, "report")
    t0 = time.time()
    try:
        os.makedirs(out, exist_ok=True)
        path = render(a.sweep_dir, out, a.title, not a.no_trajectories)
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return e.code
    except OSError as e:
        print(f"error: cannot write the report: {e}", file=sys.stderr)
        return 1
    print(f"wrote {path} ({os.path.getsize(path) / 1e6:.1f} MB, {time.time() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
