#!/usr/bin/python3
"""The strategies of a sweep compared by statistics: bootstrap bands, medians, U tests, deltas.

    /usr/bin/python3 scripts/compare.py SWEEP_DIR [--out DIR] [--times 120,300,600]
                                        [--boot N] [--seed S] [--json]

Reads the complete runs below SWEEP_DIR (summary.json "complete": true and not "crashed";
the others are listed and counted, never used) and writes into DIR (default
SWEEP_DIR/compare):

  comparison.csv        one row per grid variant x metric x time x pair of strategies:
                        variant, metric, t, a, b, n_a, n_b, median_a, median_b, diff
                        (median_a - median_b), ci_low, ci_high (95 % percentile bootstrap of
                        diff), p_mannwhitney (two-sided), cliffs_delta, p_method
  comparison.md         the same as Markdown tables (medians per strategy, then the pairs),
                        the verdict on each of the paper's claims, the excluded runs, notes
  comparison.json       all of it, machine-readable (also printed by --json)
  curves_with_bands.csv variant, t, strategy, metric, mean, lo, hi: the mean curve over runs
                        with its 95 % percentile bootstrap band (runs resampled)
  prediction.csv        one row per grid variant x strategy x map (spatial, thermal): how the
                        planner's predicted gain of the part of each plan flown compares with
                        the gain the map realised then (plans.csv): variant, strategy, map,
                        runs, plans, predicted_sum, realised_sum, ratio (realised_sum /
                        predicted_sum), ratio_ci_low, ratio_ci_high (95 % percentile bootstrap,
                        runs resampled), median_ratio (of realised / predicted over the plans
                        that predicted a gain), pearson_r, spearman_rho (predicted vs realised
                        over the plans)
  fig3a_spatial_bands, fig3b_thermal_bands (PNG + PDF): the mean curves with their bands

and prints comparison.md (or with --json the JSON) on stdout, which is how scripts/report.py
embeds it. Every random draw comes from --seed, so the same runs give the same bytes.

Metrics: thermal_gain, thermal_coverage, spatial_gain, surface_coverage, sources_found (from
entropy.csv; coverage in %), first_found_t (the time the first source of summary.json was
found) and first_person_t (the same for sources of kind "person", when there are any). A
value at time t is that of the last frame at or before t; a run that ends before t gives
none. A run that has found nothing by t has first_found_t = t: right-censored at t.

Prediction vs realisation: the plans of a strategy's runs pooled, those with a predicted
gain of the flown part (local plans and recovery turns; not global moves, escapes, fallbacks
or emergency stops) and a realised one. Under mi the thermal terms are not computed
(predicted 0): its thermal ratio and correlations are undefined (empty). Runs without
plans.csv or its prediction columns are left out of this section only.

Exit codes (as mmx_runs): 0 written, 1 cannot write, 2 usage / nothing to compare,
3 a malformed or unreadable file (named).
"""

import json
import os
import sys
import zlib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mmx_runs  # noqa: E402
import plot_entropy  # noqa: E402
from mmx_runs import COLORS, LABELS, STRATEGIES, InputError  # noqa: E402

import numpy as np  # noqa: E402

# (key, label, scale, decimals). Curves are drawn for the entropy.csv columns.
CURVE_METRICS = (("thermal_gain", "thermal gain (bits)", 1.0, 0),
                 ("thermal_coverage", "thermal coverage (%)", 100.0, 1),
                 ("spatial_gain", "spatial gain (bits)", 1.0, 0),
                 ("surface_coverage", "surface coverage (%)", 100.0, 1),
                 ("sources_found", "people / heat sources found", 1.0, 1))
TIME_METRICS = (("first_found_t", "first source found (s)", 1.0, 1),
                ("first_person_t", "first person found (s)", 1.0, 1))
LOWER_IS_BETTER = {"first_found_t", "first_person_t"}

# The paper's claims: (text, metric, [(a, b)] whose diff a - b must be > 0).
CLAIMS = (("thermal: CMI+MI > MI+MI", "thermal_gain", [("cmi_mi", "mi_mi")]),
          ("thermal: MI+MI > MI", "thermal_gain", [("mi_mi", "mi")]),
          ("spatial: MI mildly ahead (MI > MI+MI and MI > CMI+MI)", "spatial_gain",
           [("mi", "mi_mi"), ("mi", "cmi_mi")]))
# The p condition guards against the percentile bootstrap's too narrow CIs at a few runs.
CLAIM_RULE = ("at the last time, reproduced when for every difference the claim names the 95 % "
              "bootstrap CI excludes 0 in the claimed direction and the Mann-Whitney p < 0.05; "
              "reversed when that holds in the other direction for any of them; else not "
              "reproduced")
ALPHA = 0.05

CSV_COLUMNS = ("variant", "metric", "t", "a", "b", "n_a", "n_b", "median_a", "median_b", "diff",
               "ci_low", "ci_high", "p_mannwhitney", "cliffs_delta", "p_method")

# plans.csv: (map, predicted column, realised column).
PREDICTION_MAPS = (("spatial", "predicted_spatial_flown", "realised_spatial"),
                   ("thermal", "predicted_thermal_flown", "realised_thermal"))
PREDICTION_COLUMNS = ("variant", "strategy", "map", "runs", "plans", "predicted_sum",
                      "realised_sum", "ratio", "ratio_ci_low", "ratio_ci_high", "median_ratio",
                      "pearson_r", "spearman_rho")


# ---------------------------------------------------------------------------------------
# Statistics

def rng_for(seed, *key):
    """A generator per quantity, keyed by name: adding a metric changes no other number."""
    return np.random.default_rng([seed, zlib.crc32("/".join(map(str, key)).encode())])


def cliffs_delta(a, b):
    """P(a > b) - P(a < b) over all pairs, exactly."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    diff = a[:, None] - b[None, :]
    return float((np.sum(diff > 0) - np.sum(diff < 0)) / diff.size)


def mann_whitney(a, b):
    """(two-sided p, method). The exact null distribution when there are no ties (it assumes
    none); with ties the normal approximation with tie and continuity correction. All
    values equal: no evidence either way, p = 1."""
    from scipy.stats import mannwhitneyu

    pooled = np.concatenate([a, b])
    if np.all(pooled == pooled[0]):
        return 1.0, "all tied"
    method = "exact" if np.unique(pooled).size == pooled.size else "asymptotic"
    return float(mannwhitneyu(a, b, alternative="two-sided", method=method).pvalue), method


def boot_counts(rng, n, n_boot):
    """[n_boot, n]: how often each of n runs is drawn in each bootstrap resample."""
    idx = rng.integers(0, n, size=(n_boot, n))
    return (idx[:, :, None] == np.arange(n)).sum(axis=1)


def boot_median_diff(a, b, n_boot, rng):
    """95 % percentile bootstrap CI of median(a) - median(b), each sample resampled alone."""
    ia = rng.integers(0, len(a), size=(n_boot, len(a)))
    ib = rng.integers(0, len(b), size=(n_boot, len(b)))
    d = np.median(np.asarray(a)[ia], axis=1) - np.median(np.asarray(b)[ib], axis=1)
    lo, hi = np.percentile(d, [2.5, 97.5])
    return float(lo), float(hi)


def boot_mean_band(values, n_boot, rng):
    """(mean, lo, hi) per column of values[runs, grid]: the 95 % percentile bootstrap band of
    the mean over runs. NaN cells are left out of each mean, as in plot_entropy."""
    ok = np.isfinite(values)
    w = boot_counts(rng, values.shape[0], n_boot).astype(float)
    with np.errstate(invalid="ignore", divide="ignore"):
        means = (w @ np.where(ok, values, 0.0)) / (w @ ok)
        mean = np.nanmean(values, axis=0)
        lo, hi = np.nanpercentile(means, [2.5, 97.5], axis=0)
    return mean, lo, hi


def correlations(x, y):
    """(Pearson r, Spearman rho) of paired samples; NaN when fewer than 3 pairs or either
    side is constant (no correlation is defined)."""
    from scipy.stats import pearsonr, spearmanr

    if x.size < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return np.nan, np.nan
    return float(pearsonr(x, y)[0]), float(spearmanr(x, y)[0])


def boot_ratio_ci(predicted, realised, n_boot, rng):
    """95 % percentile bootstrap CI of sum(realised) / sum(predicted) with whole runs resampled
    (the plans of a run are not independent); per-run sums in, NaN without a positive
    predicted sum in some resample."""
    w = boot_counts(rng, predicted.size, n_boot).astype(float)
    den = w @ predicted
    with np.errstate(invalid="ignore", divide="ignore"):
        ratios = np.where(den > 0, (w @ realised) / den, np.nan)
    if not np.all(np.isfinite(ratios)):
        return np.nan, np.nan
    lo, hi = np.percentile(ratios, [2.5, 97.5])
    return float(lo), float(hi)


def prediction_row(variant, strategy, name, per_run, n_boot, rng):
    """One row of prediction.csv from [(predicted, realised)] arrays per run (usable plans)."""
    predicted = np.concatenate([p for p, _r in per_run])
    realised = np.concatenate([r for _p, r in per_run])
    p_sum, r_sum = float(predicted.sum()), float(realised.sum())
    gained = predicted > 0
    r, rho = correlations(predicted, realised)
    lo, hi = boot_ratio_ci(np.array([p.sum() for p, _r in per_run]),
                           np.array([r_.sum() for _p, r_ in per_run]), n_boot, rng)
    return {"variant": variant, "strategy": strategy, "map": name, "runs": len(per_run),
            "plans": int(predicted.size), "predicted_sum": p_sum, "realised_sum": r_sum,
            "ratio": r_sum / p_sum if p_sum > 0 else np.nan, "ratio_ci_low": lo,
            "ratio_ci_high": hi,
            "median_ratio": (float(np.median(realised[gained] / predicted[gained]))
                             if gained.any() else np.nan),
            "pearson_r": r, "spearman_rho": rho}


# ---------------------------------------------------------------------------------------
# Values of a run

def first_found(run, kind=None):
    """Earliest first_found_t of the run's sources (of `kind` if given); inf if never found;
    None when the run has no such source."""
    path = os.path.join(run.path, "summary.json")
    times = [t for _n, k, _p, t in mmx_runs.summary_sources(run.summary, path)
             if kind is None or k == kind]
    if not times:
        return None
    found = [t for t in times if t is not None]
    return min(found) if found else np.inf


def value_at(run, metric, t, scale=1.0):
    """The run's metric at time t (NaN when the run ends before t). For first_*_t: the
    find time, or t itself when nothing was found by t (right-censored)."""
    times = run.entropy["t"]
    if times[-1] < t - 1e-6:
        return np.nan
    if metric in LOWER_IS_BETTER:
        found = first_found(run, "person" if metric == "first_person_t" else None)
        return np.nan if found is None else min(found, t)
    i = int(np.searchsorted(times, t + 1e-6, side="right")) - 1
    return np.nan if i < 0 else float(run.entropy[metric][i]) * scale


def flown_plans(run):
    """{map: (predicted, realised)} over the run's plans that have both; None when the run
    has no plans.csv with the prediction columns."""
    plans = mmx_runs.read_plans(run.path)
    if plans is None:
        return None
    out = {}
    for name, predicted, realised in PREDICTION_MAPS:
        ok = np.isfinite(plans[predicted]) & np.isfinite(plans[realised])
        out[name] = (plans[predicted][ok], plans[realised][ok])
    return out


def compare_prediction(variant, by_strategy, n_boot, seed):
    """(rows of prediction.csv, runs left out for want of prediction columns)."""
    rows, missing = [], 0
    for s in (s for s in STRATEGIES if s in by_strategy):
        per_run = []
        for r in by_strategy[s]:
            plans = flown_plans(r)
            if plans is None:
                missing += 1
            else:
                per_run.append(plans)
        if not per_run:
            continue
        for name, _p, _r in PREDICTION_MAPS:
            rows.append(prediction_row(variant, s, name, [p[name] for p in per_run], n_boot,
                                       rng_for(seed, variant, "prediction", s, name)))
    return rows, missing


def metrics_of(runs):
    """The metrics the runs support: first_person_t only when some source is a person."""
    has_person = any(first_found(r, "person") is not None for r in runs)
    return CURVE_METRICS + tuple(m for m in TIME_METRICS
                                 if m[0] != "first_person_t" or has_person)


# ---------------------------------------------------------------------------------------
# One variant of a sweep

def pairs_of(strategies):
    """(a, b) with a the later strategy of STRATEGIES: CMI+MI - MI+MI, CMI+MI - MI, MI+MI - MI."""
    present = [s for s in STRATEGIES if s in strategies]
    return [(present[i], present[j]) for i in range(len(present) - 1, 0, -1)
            for j in range(i - 1, -1, -1)]


def compare_variant(variant, by_strategy, times, n_boot, seed):
    """{"medians": [...], "pairs": [...], "claims": [...]} for one group of runs."""
    all_runs = [r for rs in by_strategy.values() for r in rs]
    medians, pairs = [], []
    for metric, _label, scale, _dec in metrics_of(all_runs):
        for t in times:
            vals = {s: np.array([value_at(r, metric, t, scale) for r in rs])
                    for s, rs in by_strategy.items()}
            vals = {s: v[np.isfinite(v)] for s, v in vals.items()}
            for s in (s for s in STRATEGIES if s in vals and vals[s].size):
                censored = int(np.sum(vals[s] >= t)) if metric in LOWER_IS_BETTER else 0
                medians.append({"metric": metric, "t": t, "strategy": s, "n": int(vals[s].size),
                                "median": float(np.median(vals[s])), "censored": censored})
            for a, b in pairs_of(vals):
                if vals[a].size and vals[b].size:
                    pairs.append(pair_row(variant, metric, t, a, b, vals[a], vals[b],
                                          n_boot, rng_for(seed, variant, metric, t, a, b)))
    prediction, missing = compare_prediction(variant, by_strategy, n_boot, seed)
    return {"medians": medians, "pairs": pairs,
            "claims": judge_claims(pairs, max(times)), "prediction": prediction,
            "runs_without_prediction": missing}


def pair_row(variant, metric, t, a, b, xa, xb, n_boot, rng):
    lo, hi = boot_median_diff(xa, xb, n_boot, rng)
    p, method = mann_whitney(xa, xb)
    med_a, med_b = float(np.median(xa)), float(np.median(xb))
    return {"variant": variant, "metric": metric, "t": t, "a": a, "b": b, "n_a": int(xa.size),
            "n_b": int(xb.size), "median_a": med_a, "median_b": med_b, "diff": med_a - med_b,
            "ci_low": lo, "ci_high": hi, "p_mannwhitney": p,
            "cliffs_delta": cliffs_delta(xa, xb), "p_method": method}


def oriented(row, a, b):
    """(diff, ci_low, ci_high, p, delta) of a - b from the row of (a, b) or of (b, a)."""
    if (row["a"], row["b"]) == (a, b):
        return row["diff"], row["ci_low"], row["ci_high"], row["p_mannwhitney"], row["cliffs_delta"]
    return (-row["diff"], -row["ci_high"], -row["ci_low"], row["p_mannwhitney"],
            -row["cliffs_delta"])


def judge_claims(pairs, t):
    """[{"claim", "verdict", "t", "evidence": [(a, b, diff, lo, hi, p, delta)]}] by CLAIM_RULE;
    a claim whose pairs are not all there is "not testable"."""
    out = []
    for text, metric, wanted in CLAIMS:
        evidence = []
        for a, b in wanted:
            row = next((r for r in pairs if r["metric"] == metric and r["t"] == t
                        and {r["a"], r["b"]} == {a, b}), None)
            if row is not None:
                evidence.append((a, b) + oriented(row, a, b))
        if len(evidence) < len(wanted):
            verdict = "not testable"
        elif any(hi < 0 and p < ALPHA for _a, _b, _d, _lo, hi, p, _dl in evidence):
            verdict = "reversed"
        elif all(lo > 0 and p < ALPHA for _a, _b, _d, lo, _hi, p, _dl in evidence):
            verdict = "reproduced"
        else:
            verdict = "not reproduced"
        out.append({"claim": text, "metric": metric, "t": t, "verdict": verdict,
                    "evidence": evidence})
    return out


def curves_variant(variant, by_strategy, n_boot, seed):
    """{metric: {strategy: (grid, mean, lo, hi)}} on plot_entropy's common grid."""
    out = {}
    for metric, _label, scale, _dec in CURVE_METRICS:
        for s in (s for s in STRATEGIES if s in by_strategy):
            grid, values = plot_entropy.common_grid(
                [(r.entropy["t"], r.entropy[metric] * scale) for r in by_strategy[s]])
            band = boot_mean_band(values, n_boot, rng_for(seed, variant, "curve", metric, s))
            out.setdefault(metric, {})[s] = (grid,) + band
    return out


# ---------------------------------------------------------------------------------------
# Output

def num(v):
    """A CSV number: 10 significant digits, '' for NaN, 'inf' kept."""
    return "" if v is None or (isinstance(v, float) and np.isnan(v)) else f"{v:.10g}"


def write_atomic(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


def rows_csv(results, key, columns):
    """The rows res[key] of every variant as CSV with the given columns."""
    lines = [",".join(columns)]
    for res in results:
        for r in res[key]:
            lines.append(",".join(num(r[c]) if isinstance(r[c], float) else str(r[c])
                                  for c in columns))
    return "\n".join(lines) + "\n"


def curves_csv(curves):
    lines = ["variant,t,strategy,metric,mean,lo,hi"]
    for variant, by_metric in curves:
        for metric, by_strategy in by_metric.items():
            for s, (grid, mean, lo, hi) in by_strategy.items():
                lines += [f"{variant},{g:.6g},{s},{metric},{num(m)},{num(lo_)},{num(hi_)}"
                          for g, m, lo_, hi_ in zip(grid, mean, lo, hi)]
    return "\n".join(lines) + "\n"


METRIC_INFO = {m[0]: m for m in CURVE_METRICS + TIME_METRICS}


def fmt(v, dec):
    return "–" if v is None or not np.isfinite(v) else f"{v:,.{dec}f}"


def fmt_p(p):
    return "–" if not np.isfinite(p) else (f"{p:.2g}" if p < 0.001 else f"{p:.3f}")


def median_cell(m, dec):
    # With half the runs or more censored, the median is only a lower bound.
    bound = "≥ " if m["censored"] * 2 >= m["n"] and m["censored"] else ""
    return f"{bound}{fmt(m['median'], dec)} (n={m['n']})"


def medians_md(res):
    present = [s for s in STRATEGIES if any(m["strategy"] == s for m in res["medians"])]
    out = ["| metric | t (s) | " + " | ".join(LABELS[s] for s in present) + " |",
           "|---|---:|" + "---:|" * len(present)]
    keys = sorted({(m["metric"], m["t"]) for m in res["medians"]},
                  key=lambda k: (list(METRIC_INFO).index(k[0]), k[1]))
    for metric, t in keys:
        _k, label, _s, dec = METRIC_INFO[metric]
        cells = []
        for s in present:
            m = next((m for m in res["medians"] if (m["metric"], m["t"], m["strategy"]) ==
                      (metric, t, s)), None)
            cells.append("–" if m is None else median_cell(m, dec))
        out.append(f"| {label} | {t:g} | " + " | ".join(cells) + " |")
    return out


def pairs_md(res):
    out = ["| metric | t (s) | a − b | diff of medians | 95 % CI | p (Mann–Whitney) | "
           "Cliff's δ |", "|---|---:|---|---:|---:|---:|---:|"]
    for r in res["pairs"]:
        dec = METRIC_INFO[r["metric"]][3]
        out.append(f"| {METRIC_INFO[r['metric']][1]} | {r['t']:g} | {LABELS[r['a']]} − "
                   f"{LABELS[r['b']]} | {fmt(r['diff'], dec)} | [{fmt(r['ci_low'], dec)}, "
                   f"{fmt(r['ci_high'], dec)}] | {fmt_p(r['p_mannwhitney'])} | "
                   f"{r['cliffs_delta']:+.2f} |")
    return out


def claims_md(res):
    out = []
    for c in res["claims"]:
        dec = METRIC_INFO[c["metric"]][3]
        ev = "; ".join(f"{LABELS[a]} − {LABELS[b]} = {fmt(d, dec)} [{fmt(lo, dec)}, "
                       f"{fmt(hi, dec)}], p = {fmt_p(p)}, δ = {dl:+.2f}"
                       for a, b, d, lo, hi, p, dl in c["evidence"])
        out.append(f"- {c['claim']} — **{c['verdict']}** at {c['t']:g} s"
                   + (f" ({ev})" if ev else ""))
    return out


def prediction_md(res):
    if not res["prediction"]:
        return ["(no run has plans.csv with the prediction columns)"]
    out = ["| strategy | map | plans (runs) | Σ predicted (bits) | Σ realised (bits) | "
           "Σ realised / Σ predicted [95 % CI] | median per-plan ratio | Pearson r | "
           "Spearman ρ |", "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for r in res["prediction"]:
        out.append(f"| {LABELS[r['strategy']]} | {r['map']} | {r['plans']} ({r['runs']}) | "
                   f"{fmt(r['predicted_sum'], 0)} | {fmt(r['realised_sum'], 0)} | "
                   f"{fmt(r['ratio'], 3)} [{fmt(r['ratio_ci_low'], 3)}, "
                   f"{fmt(r['ratio_ci_high'], 3)}] | {fmt(r['median_ratio'], 3)} | "
                   f"{fmt(r['pearson_r'], 3)} | {fmt(r['spearman_rho'], 3)} |")
    if res["runs_without_prediction"]:
        out += ["", f"{res['runs_without_prediction']} run(s) without the prediction columns "
                "of plans.csv left out of this table."]
    return out


def notes_md(n_boot, seed):
    return [
        f"- Differences are of medians over runs (a − b); CI: 95 % percentile bootstrap, "
        f"{n_boot} resamples of each strategy's runs, seed {seed}.",
        "- p: two-sided Mann–Whitney U (scipy); exact null distribution when the pooled values "
        "have no ties, else the normal approximation with tie and continuity correction "
        "(column p_method of comparison.csv). Cliff's δ = P(a > b) − P(a < b) over all pairs.",
        "- A value at t is the run's last frame at or before t; coverage in %.",
        "- first_found_t / first_person_t: the time the first source (person) was found; a run "
        "that had found none by t counts as t (right-censored). Ranks then tie all censored "
        "runs at t, which is conservative; a median shown as \"≥\" is a lower bound. Lower is "
        "better: a negative difference means a finds sooner.",
        f"- Paper claims: {CLAIM_RULE}.",
        "- Prediction vs realisation: per plan, the planner's predicted gain of the views in "
        "the part flown before the next plan (spatial: the ToF term; thermal: the strategy's "
        "thermal terms) against the decrease of the map's entropy over that interval "
        "(plans.csv). Plans of all runs of a strategy pooled; the ratio's CI resamples whole "
        "runs; the median ratio is over plans with a positive prediction. No p-values: "
        "successive plans of a run are not independent.",
        "- Only complete runs (summary.json \"complete\": true, not crashed) enter; the others "
        "are listed above.",
    ]


def variant_md(res):
    title = f"## Variant {res['variant']}" if res["variant"] else "## Comparison"
    counts = ", ".join(f"{LABELS[s]} {n}" for s, n in res["runs"].items())
    lines = [title, "", f"Complete runs used: {sum(res['runs'].values())} ({counts}); "
             f"excluded: {len(res['excluded'])}."]
    lines += [f"- excluded `{p}`: {why}" for p, why in res["excluded"]]
    lines += ["", "### Medians per strategy", ""] + medians_md(res)
    lines += ["", "### Pairwise differences", ""] + (pairs_md(res) if res["pairs"] else
                                                      ["(fewer than two strategies)"])
    lines += ["", "### Paper claims", ""] + claims_md(res)
    lines += ["", "### Prediction vs realisation", ""] + prediction_md(res) + [""]
    return lines


def comparison_md(sweep, results, n_boot, seed, notes=()):
    lines = [f"# Strategy comparison: {sweep}", ""]
    for res in results:
        lines += variant_md(res)
    lines += ["### Notes", ""] + [f"- {n}" for n in notes] + notes_md(n_boot, seed)
    return "\n".join(lines) + "\n"


def jsonable(v):
    """NaN and inf as null: strict JSON."""
    if isinstance(v, float):
        return v if np.isfinite(v) else None
    if isinstance(v, dict):
        return {k: jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [jsonable(x) for x in v]
    return v


def comparison_json(sweep, results, times, n_boot, seed, notes=()):
    return json.dumps(jsonable({"sweep": sweep, "times": list(times), "boot": n_boot,
                                "seed": seed, "claim_rule": CLAIM_RULE, "notes": list(notes),
                                "variants": results}),
                      indent=1, ensure_ascii=False) + "\n"


def plot_bands(by_metric, out_dir, unit):
    """Fig. 3 style: mean over runs per strategy with its bootstrap band."""
    plt = plot_entropy._style()
    div = 60.0 if unit == "min" else 1.0
    written = []
    for metric, stem, title in (("spatial_gain", "fig3a_spatial_bands", "(a) Spatial map"),
                                ("thermal_gain", "fig3b_thermal_bands", "(b) Thermal map")):
        fig, ax = plt.subplots(figsize=(4.6, 3.3), constrained_layout=True)
        for s, (grid, mean, lo, hi) in by_metric[metric].items():
            ax.fill_between(grid / div, lo, hi, color=COLORS[s], alpha=0.2, linewidth=0)
            ax.plot(grid / div, mean, color=COLORS[s], linewidth=1.8, label=LABELS[s])
        ax.set_xlabel(f"Time ({unit})")
        ax.set_ylabel("Information gained (bits)")
        ax.set_title(title)
        ax.legend(loc="lower right", frameon=False, title="mean, 95 % bootstrap band")
        plot_entropy._save(fig, out_dir, stem, written)
        plt.close(fig)
    return written


# ---------------------------------------------------------------------------------------
# Command line

def parse_times(text):
    try:
        times = [float(x) for x in text.split(",")]
        if not times or any(not t > 0 for t in times):
            raise ValueError
    except ValueError:
        raise InputError(f"--times: expected positive seconds like 120,300,600, got {text!r}",
                         mmx_runs.EXIT_USAGE)
    return sorted(set(times))


def group(root, log):
    """{variant: ({strategy: [Run]}, [(folder, why)] excluded)}; crashed runs are excluded."""
    runs, skipped = mmx_runs.collect_runs(root, log=log)
    used = [r for r in runs if r.summary.get("crashed") is not True]
    skipped += [(r.path, f"crashed ({r.summary.get('crash', 'no reason given')})")
                for r in runs if r not in used]
    by_variant = plot_entropy.group_runs(used, root)
    excluded = {}
    for path, why in skipped:
        excluded.setdefault(mmx_runs.variant_of(path, root), []).append(
            (os.path.relpath(path, root), why))
    groups = {v: (by_variant.get(v, {}), sorted(excluded.get(v, [])))
              for v in set(by_variant) | set(excluded)}
    if not any(len(bs) >= 2 for bs, _ex in groups.values()):
        raise InputError(f"{root}: nothing to compare: no variant has complete runs of two "
                         f"strategies ({len(used)} complete, {len(skipped)} excluded)",
                         mmx_runs.EXIT_USAGE)
    return groups


def usable_times(times, groups):
    """(times, notes): the --times no run reaches are dropped; if that leaves none (a short
    sweep under the default times, as report.py runs it), the end of the shortest run."""
    ends = [r.entropy["t"][-1] for bs, _ex in groups.values() for rs in bs.values() for r in rs]
    keep = [t for t in times if t <= max(ends) + 1e-6]
    notes = []
    if len(keep) < len(times):
        notes.append(f"--times beyond the longest run ({max(ends):g} s) left out: "
                     + ", ".join(f"{t:g}" for t in times if t not in keep) + " s.")
    if not keep:
        keep = [float(min(ends))]
        notes.append(f"compared at the end of the shortest run instead, {keep[0]:g} s.")
    return keep, notes


def run(sweep, out, times, n_boot, seed, log):
    """Computes and writes everything; returns (markdown, json text)."""
    results, curves, written = [], [], []
    groups = group(sweep, log)
    times, notes = usable_times(times, groups)
    for n in notes:
        print(f"note: {n}", file=log)
    for variant, (by_strategy, excluded) in sorted(groups.items()):
        res = {"variant": variant, "excluded": excluded,
               "runs": {s: len(by_strategy[s]) for s in STRATEGIES if s in by_strategy}}
        if not by_strategy:
            res.update(medians=[], pairs=[], claims=[], prediction=[],
                       runs_without_prediction=0)
            results.append(res)
            continue
        res.update(compare_variant(variant, by_strategy, times, n_boot, seed))
        results.append(res)
        by_metric = curves_variant(variant, by_strategy, n_boot, seed)
        curves.append((variant, by_metric))
        out_dir = os.path.join(out, variant) if variant else out
        os.makedirs(out_dir, exist_ok=True)
        written += plot_bands(by_metric, out_dir, plot_entropy.time_unit(by_strategy))
    md = comparison_md(sweep, results, n_boot, seed, notes)
    js = comparison_json(sweep, results, times, n_boot, seed, notes)
    for name, text in (("comparison.csv", rows_csv(results, "pairs", CSV_COLUMNS)),
                       ("comparison.md", md),
                       ("comparison.json", js), ("curves_with_bands.csv", curves_csv(curves)),
                       ("prediction.csv", rows_csv(results, "prediction", PREDICTION_COLUMNS))):
        write_atomic(os.path.join(out, name), text)
        written.append(os.path.join(out, name))
    print(f"compare: wrote {len(written)} files to {out}", file=log)
    return md, js


def main(argv=None):
    p = mmx_runs.sweep_parser(__doc__, "SWEEP_DIR/compare")
    p.add_argument("--times", default="120,300,600",
                   help="comparison times in seconds (default 120,300,600: 2, 5, 10 min)")
    p.add_argument("--boot", type=int, default=2000, help="bootstrap resamples (default 2000)")
    p.add_argument("--seed", type=int, default=1, help="seed of the bootstrap (default 1)")
    p.add_argument("--json", action="store_true",
                   help="print comparison.json instead of comparison.md on stdout")
    a = p.parse_args(argv)
    try:
        if a.boot < 100:
            raise InputError(f"--boot: at least 100 resamples, got {a.boot}", mmx_runs.EXIT_USAGE)
        times = parse_times(a.times)
        out = a.out or os.path.join(a.sweep_dir, "compare")
        os.makedirs(out, exist_ok=True)
        md, js = run(a.sweep_dir, out, times, a.boot, a.seed, sys.stderr)
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return e.code
    except OSError as e:
        print(f"error: cannot write the comparison: {e}", file=sys.stderr)
        return 1
    sys.stdout.write(js if a.json else md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
