"""scripts/compare.py, prediction vs realisation: the ratios and correlations of plans.csv's
predicted and realised gains against a brute-force computation on a tiny synthetic sweep."""

import csv
import json
import os
import random
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402

import compare  # noqa: E402
import synth_runs  # noqa: E402

PLANS_HEADER = ("t,mode,candidates,feasible,moves,chosen,hover,start_depth,gain_spatial,"
                "gain_thermal_mi,gain_m_z_given_o,gain_m_o_given_z,gain_total,duration,rate,"
                "wall_ms,flown,predicted_spatial_flown,predicted_thermal_flown,"
                "realised_spatial,realised_thermal")
# Per strategy: realised = factor * predicted (+ noise), spatial and thermal.
FACTORS = {"mi": (0.8, None), "cmi_mi": (0.5, 0.3)}


def write_plans(run_dir, strategy, seed, n=40):
    """plans.csv with n local plans and every fifth a global one (no prediction); returns the
    local plans' (predicted, realised) per map."""
    rng = random.Random(f"plans/{strategy}/{seed}")
    fs, ft = FACTORS[strategy]
    kept = {"spatial": ([], []), "thermal": ([], [])}
    lines = [PLANS_HEADER]
    for i in range(n):
        t = 1.0 + i
        real_s, real_t = rng.uniform(0, 300), rng.uniform(-5, 40)
        if i % 5 == 4:
            lines.append(f"{t:.3f},global,0,0,0,-1,0,1,0,0,0,0,50,9,5,1.0,1.000,,,"
                         f"{real_s:.6f},{real_t:.6f}")
            continue
        pred_s = rng.uniform(10, 400)
        pred_t = 0.0 if ft is None else rng.uniform(0, 60)
        real_s = fs * pred_s + rng.gauss(0, 20)
        real_t = rng.gauss(0, 1) if ft is None else ft * pred_t + rng.gauss(0, 4)
        lines.append(f"{t:.3f},local,100,80,70,3,0,1,{pred_s:.6f},0,0,0,{pred_s:.6f},2,1,1.0,"
                     f"1.000,{pred_s:.6f},{pred_t:.6f},{real_s:.6f},{real_t:.6f}")
        for name, p, r in (("spatial", pred_s, real_s), ("thermal", pred_t, real_t)):
            kept[name][0].append(float(f"{p:.6f}"))
            kept[name][1].append(float(f"{r:.6f}"))
    with open(os.path.join(run_dir, "plans.csv"), "w") as f:
        f.write("\n".join(lines) + "\n")
    return kept


def ranks(x):
    """Ranks 1..n of distinct values."""
    r = np.empty(len(x))
    r[np.argsort(x)] = np.arange(1, len(x) + 1)
    return r


class PredictionTest(synth_runs.SweepCase):
    def setUp(self):
        super().setUp()
        self.kept = {}
        for s in FACTORS:
            for seed in (1, 2, 3):
                d = os.path.join(self.sweep, s, f"seed_{seed:03d}")
                synth_runs.write_run(d, s, seed, 20.0, with_map=False)
                self.kept[s, seed] = write_plans(d, s, seed)
        # A run written before plans.csv had the prediction columns: left out of the section.
        old = os.path.join(self.sweep, "mi", "seed_004")
        synth_runs.write_run(old, "mi", 4, 20.0, with_map=False)
        with open(os.path.join(old, "plans.csv"), "w") as f:
            f.write("t,mode,gain_total\n1.000,local,5\n")

    def compare(self, out):
        return synth_runs.capture_main(compare.main, [self.sweep, "--out", out, "--times",
                                                      "10,20", "--boot", "300"])

    def pooled(self, strategy, name):
        p = np.concatenate([self.kept[strategy, s][name][0] for s in (1, 2, 3)])
        r = np.concatenate([self.kept[strategy, s][name][1] for s in (1, 2, 3)])
        return p, r

    def test_ratios_and_correlations_match_brute_force(self):
        out1, out2 = os.path.join(self.tmp, "c1"), os.path.join(self.tmp, "c2")
        code, md, err = self.compare(out1)
        self.assertEqual(code, 0, err)
        self.assertEqual(self.compare(out2)[0], 0)
        with open(os.path.join(out1, "prediction.csv"), "rb") as f1, \
                open(os.path.join(out2, "prediction.csv"), "rb") as f2:
            self.assertEqual(f1.read(), f2.read())
        with open(os.path.join(out1, "prediction.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(tuple(rows[0]), compare.PREDICTION_COLUMNS)
        self.assertEqual([(r["strategy"], r["map"]) for r in rows],
                         [("mi", "spatial"), ("mi", "thermal"), ("cmi_mi", "spatial"),
                          ("cmi_mi", "thermal")])
        for r in rows:
            p, real = self.pooled(r["strategy"], r["map"])
            self.assertEqual((r["runs"], int(r["plans"])), ("3", 3 * 32))  # global rows left out
            self.assertAlmostEqual(float(r["realised_sum"]), real.sum(), places=3)
            if r["strategy"] == "mi" and r["map"] == "thermal":
                # mi predicts no thermal gain: nothing to divide by or correlate with.
                for c in ("ratio", "ratio_ci_low", "median_ratio", "pearson_r", "spearman_rho"):
                    self.assertEqual(r[c], "", c)
                continue
            ratio = real.sum() / p.sum()
            self.assertAlmostEqual(float(r["ratio"]), ratio, places=8)
            self.assertLess(float(r["ratio_ci_low"]), ratio)
            self.assertGreater(float(r["ratio_ci_high"]), ratio)
            gained = p > 0
            self.assertAlmostEqual(float(r["median_ratio"]),
                                   float(np.median(real[gained] / p[gained])), places=8)
            self.assertAlmostEqual(float(r["pearson_r"]), np.corrcoef(p, real)[0, 1], places=8)
            self.assertAlmostEqual(float(r["spearman_rho"]),
                                   np.corrcoef(ranks(p), ranks(real))[0, 1], places=8)
        factor = {(r["strategy"], r["map"]): float(r["ratio"]) for r in rows if r["ratio"]}
        self.assertAlmostEqual(factor["cmi_mi", "spatial"], 0.5, delta=0.05)
        self.assertAlmostEqual(factor["cmi_mi", "thermal"], 0.3, delta=0.05)
        self.assertIn("### Prediction vs realisation", md)
        self.assertIn("| CMI+MI | thermal | 96 (3) |", md)
        self.assertIn("1 run(s) without the prediction columns", md)
        with open(os.path.join(out1, "comparison.json"), encoding="utf-8") as f:
            js = json.load(f)
        variant = js["variants"][0]
        self.assertEqual(variant["runs_without_prediction"], 1)
        self.assertEqual(len(variant["prediction"]), 4)
        self.assertIsNone(variant["prediction"][1]["ratio"])     # mi thermal: null

    def test_a_malformed_plans_csv_exits_3_naming_it(self):
        path = os.path.join(self.sweep, "cmi_mi", "seed_002", "plans.csv")
        with open(path, "a") as f:
            f.write("99.000,local,1,1,1,1,0,1,1,0,0,0,1,1,1,1,1,oops,1,1,1\n")
        code, _out, err = self.compare(os.path.join(self.tmp, "c"))
        self.assertEqual(code, 3)
        self.assertIn(path, err)


if __name__ == "__main__":
    unittest.main()
