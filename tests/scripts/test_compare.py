"""scripts/compare.py: the statistics against brute force and scipy, the claim rule, the files,
incomplete runs, grid sweeps and the documented errors."""

import csv
import io
import itertools
import json
import os
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402
from scipy.stats import mannwhitneyu  # noqa: E402

import compare  # noqa: E402
import synth_runs  # noqa: E402


def run_main(*args):
    return synth_runs.capture_main(compare.main, args)


class CliffsDeltaTest(unittest.TestCase):
    def brute(self, a, b):
        s = sum(int(x > y) - int(x < y) for x, y in itertools.product(a.tolist(), b.tolist()))
        return s / (len(a) * len(b))

    def test_known_values(self):
        self.assertEqual(compare.cliffs_delta([5, 6, 7], [1, 2]), 1.0)
        self.assertEqual(compare.cliffs_delta([1, 2], [5, 6, 7]), -1.0)
        self.assertEqual(compare.cliffs_delta([3, 3], [3, 3, 3]), 0.0)
        # 3 vs 3 ties; the other five pairs favour a.
        self.assertAlmostEqual(compare.cliffs_delta([3, 4], [1, 2, 3]), 5 / 6)

    def test_matches_brute_force_with_ties(self):
        rng = np.random.default_rng(7)
        for _ in range(20):
            a = rng.integers(0, 6, size=rng.integers(1, 12))
            b = rng.integers(0, 6, size=rng.integers(1, 12))
            self.assertAlmostEqual(compare.cliffs_delta(a, b), self.brute(a, b), places=12)


class MannWhitneyTest(unittest.TestCase):
    def test_exact_known_case(self):
        # Complete separation of 5 and 5: two of the C(10,5) = 252 rank splits are as extreme.
        p, method = compare.mann_whitney(np.arange(1.0, 6), np.arange(6.0, 11))
        self.assertEqual(method, "exact")
        self.assertAlmostEqual(p, 2 / 252, places=12)

    def test_ties_use_the_tie_corrected_normal_approximation(self):
        a, b = np.array([1.0, 2, 2, 3, 5]), np.array([2.0, 3, 4, 4, 6, 7])
        p, method = compare.mann_whitney(a, b)
        self.assertEqual(method, "asymptotic")
        want = mannwhitneyu(a, b, alternative="two-sided", method="asymptotic").pvalue
        self.assertAlmostEqual(p, want, places=12)

    def test_all_tied_is_no_evidence(self):
        self.assertEqual(compare.mann_whitney(np.full(4, 5.0), np.full(3, 5.0)), (1.0, "all tied"))


class BootstrapTest(unittest.TestCase):
    def test_median_difference_ci_is_reproducible_and_covers_the_shift(self):
        data = np.random.default_rng(3)
        a, b = data.normal(10.0, 1.0, 30), data.normal(0.0, 1.0, 30)
        ci1 = compare.boot_median_diff(a, b, 2000, compare.rng_for(1, "x"))
        ci2 = compare.boot_median_diff(a, b, 2000, compare.rng_for(1, "x"))
        ci3 = compare.boot_median_diff(a, b, 2000, compare.rng_for(2, "x"))
        self.assertEqual(ci1, ci2)
        self.assertNotEqual(ci1, ci3)
        self.assertLess(ci1[0], 10.0)
        self.assertGreater(ci1[1], 10.0)
        self.assertGreater(ci1[0], 8.5)     # and is not uselessly wide
        self.assertLess(ci1[1], 11.5)

    def test_mean_band_covers_the_true_mean_and_skips_nan(self):
        data = np.random.default_rng(4)
        values = 5.0 + data.normal(0.0, 1.0, (40, 3))
        values[0, 2] = np.nan
        mean, lo, hi = compare.boot_mean_band(values, 2000, compare.rng_for(1, "band"))
        np.testing.assert_allclose(mean, np.nanmean(values, axis=0))
        self.assertTrue(np.all(lo < 5.0) and np.all(hi > 5.0))
        self.assertTrue(np.all(lo < mean) and np.all(mean < hi))

    def test_boot_counts_draw_n_runs_each_time(self):
        w = compare.boot_counts(compare.rng_for(1, "w"), 7, 50)
        self.assertEqual(w.shape, (50, 7))
        np.testing.assert_array_equal(w.sum(axis=1), 7)


def row(a, b, lo, hi, metric="thermal_gain", t=600.0):
    return {"metric": metric, "t": t, "a": a, "b": b, "diff": (lo + hi) / 2, "ci_low": lo,
            "ci_high": hi, "p_mannwhitney": 0.01, "cliffs_delta": 0.5}


class ClaimRuleTest(unittest.TestCase):
    def verdicts(self, pairs):
        return [c["verdict"] for c in compare.judge_claims(pairs, 600.0)]

    def test_reproduced_reversed_not_reproduced(self):
        pairs = [row("cmi_mi", "mi_mi", 100, 900),                     # CI above 0
                 row("mi_mi", "mi", -900, -100),                       # CI below 0
                 row("mi_mi", "mi", -50, 50, "spatial_gain"),          # MI - MI+MI straddles
                 row("cmi_mi", "mi", -900, -10, "spatial_gain")]       # MI - CMI+MI > 0
        self.assertEqual(self.verdicts(pairs), ["reproduced", "reversed", "not reproduced"])

    def test_spatial_claim_needs_both_pairs_and_flips_orientation(self):
        pairs = [row("mi_mi", "mi", -90, -10, "spatial_gain"),
                 row("cmi_mi", "mi", -90, -10, "spatial_gain")]
        self.assertEqual(self.verdicts(pairs)[2], "reproduced")
        pairs[1] = row("cmi_mi", "mi", 10, 90, "spatial_gain")
        self.assertEqual(self.verdicts(pairs)[2], "reversed")
        self.assertEqual(self.verdicts(pairs[:1])[2], "not testable")

    def test_a_ci_off_zero_with_a_large_p_is_not_enough(self):
        pairs = [row("cmi_mi", "mi_mi", 100, 900), row("mi_mi", "mi", -900, -100)]
        pairs[0]["p_mannwhitney"] = pairs[1]["p_mannwhitney"] = 0.33
        self.assertEqual(self.verdicts(pairs)[:2], ["not reproduced", "not reproduced"])

    def test_only_the_last_time_counts(self):
        self.assertEqual(self.verdicts([row("cmi_mi", "mi_mi", 1, 2, t=120.0)])[0],
                         "not testable")


class ValueAtTest(unittest.TestCase):
    def test_last_frame_at_or_before_and_censoring(self):
        with tempfile.TemporaryDirectory() as tmp:
            rows = synth_runs.write_run(tmp, "mi", 1, 10.0, with_map=False)
            runs, _ = compare.mmx_runs.collect_runs(tmp)
        r = runs[0]
        self.assertAlmostEqual(compare.value_at(r, "thermal_gain", 5.1), rows[24][5], places=5)
        self.assertAlmostEqual(compare.value_at(r, "surface_coverage", 5.0, 100.0),
                               100 * rows[24][6], places=4)
        self.assertTrue(np.isnan(compare.value_at(r, "thermal_gain", 10.5)))
        # synth_runs finds sources after 30 s: nothing by 10 s, censored at t.
        self.assertEqual(compare.value_at(r, "first_found_t", 10.0), 10.0)
        r.summary["sources"][2]["first_found_t"] = 7.5     # the radiator, not a person
        self.assertEqual(compare.value_at(r, "first_found_t", 10.0), 7.5)
        self.assertEqual(compare.value_at(r, "first_found_t", 5.0), 5.0)
        self.assertEqual(compare.value_at(r, "first_person_t", 10.0), 10.0)


class SweepTest(synth_runs.SweepCase):
    def compare(self, out, *extra):
        return run_main(self.sweep, "--out", out, "--times", "20,40,60", "--boot", "300",
                        *extra)

    def test_files_claims_reproducibility_and_excluded_runs(self):
        synth_runs.write_sweep(self.sweep, seeds=(1, 2, 3, 4, 5), duration=60.0,
                               with_map=False)
        bad = os.path.join(self.sweep, "cmi_mi", "seed_006")
        synth_runs.write_run(bad, "cmi_mi", 6, 20.0, complete=False, with_map=False)
        with open(os.path.join(bad, "entropy.csv"), "a") as f:
            f.write("broken line\n")     # never read: the run is not complete
        crashed = os.path.join(self.sweep, "mi", "seed_007")
        synth_runs.write_run(crashed, "mi", 7, 60.0, with_map=False)
        with open(os.path.join(crashed, "summary.json")) as f:
            summary = json.load(f)
        with open(os.path.join(crashed, "summary.json"), "w") as f:
            json.dump(dict(summary, crashed=True, crash="physics"), f)
        out1, out2 = os.path.join(self.tmp, "c1"), os.path.join(self.tmp, "c2")
        code, md, err = self.compare(out1)
        self.assertEqual(code, 0, err)
        self.assertEqual(self.compare(out2)[0], 0)
        for name in ("comparison.csv", "comparison.md", "comparison.json",
                     "curves_with_bands.csv", "fig3a_spatial_bands.png",
                     "fig3b_thermal_bands.pdf"):
            with open(os.path.join(out1, name), "rb") as f1, \
                    open(os.path.join(out2, name), "rb") as f2:
                self.assertEqual(f1.read(), f2.read(), name)
        with open(os.path.join(out1, "comparison.md"), encoding="utf-8") as f:
            self.assertEqual(f.read(), md)
        self.assertIn("excluded: 2", md)
        self.assertIn("excluded `cmi_mi/seed_006`: \"complete\": false", md)
        self.assertIn("excluded `mi/seed_007`: crashed (physics)", md)
        # synth_runs: CMI+MI gains heat fastest, then MI+MI, then MI.
        self.assertIn("thermal: CMI+MI > MI+MI — **reproduced**", md)
        self.assertIn("thermal: MI+MI > MI — **reproduced**", md)
        self.assertIn("≥ 20.0 (n=5)", md)   # no source found by 20 s: censored
        with open(os.path.join(out1, "comparison.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(tuple(rows[0]), compare.CSV_COLUMNS)
        # 5 + 2 metrics x 3 times x 3 pairs; n = 5 complete runs each, seed_006 left out.
        self.assertEqual(len(rows), 7 * 3 * 3)
        self.assertEqual({(r["n_a"], r["n_b"]) for r in rows}, {("5", "5")})
        heat = next(r for r in rows if (r["metric"], r["t"], r["a"], r["b"]) ==
                    ("thermal_gain", "60", "cmi_mi", "mi"))
        self.assertEqual(heat["cliffs_delta"], "1")
        self.assertAlmostEqual(float(heat["p_mannwhitney"]), 2 / 252, places=9)
        with open(os.path.join(out1, "comparison.json"), encoding="utf-8") as f:
            js = json.load(f)
        self.assertEqual(js["variants"][0]["excluded"][0][0], os.path.join("cmi_mi", "seed_006"))
        self.assertEqual(js["variants"][0]["runs"], {"mi": 5, "mi_mi": 5, "cmi_mi": 5})
        code, out, _err = self.compare(out2, "--json")
        self.assertEqual(json.loads(out), js)

    def test_band_csv_holds_the_mean_of_the_runs(self):
        synth_runs.write_sweep(self.sweep, strategies=("mi", "cmi_mi"), seeds=(1, 2, 3),
                               duration=10.0, with_map=False)
        out = os.path.join(self.tmp, "c")
        code, _md, err = run_main(self.sweep, "--out", out, "--times", "5,10", "--boot", "200")
        self.assertEqual(code, 0, err)
        with open(os.path.join(out, "curves_with_bands.csv"), newline="") as f:
            rows = [r for r in csv.DictReader(f)
                    if (r["strategy"], r["metric"]) == ("mi", "thermal_gain")]
        want = np.mean([[r[5] for r in synth_runs.entropy_rows("mi", s, 10.0)[0]]
                        for s in (1, 2, 3)], axis=0)
        np.testing.assert_allclose([float(r["mean"]) for r in rows], want, rtol=1e-6)
        self.assertTrue(all(float(r["lo"]) <= float(r["mean"]) <= float(r["hi"]) for r in rows))

    def test_grid_sweep_is_compared_per_variant(self):
        for s in ("mi", "cmi_mi"):
            for seed in (1, 2, 3):
                for v, n in (("a=1", 3), ("a=2", 2)):
                    if seed <= n:
                        synth_runs.write_run(os.path.join(self.sweep, s, f"seed_{seed:03d}__{v}"),
                                             s, seed, 30.0, with_map=False)
        out = os.path.join(self.tmp, "c")
        code, md, err = run_main(self.sweep, "--out", out, "--times", "30", "--boot", "200")
        self.assertEqual(code, 0, err)
        self.assertIn("## Variant a=1", md)
        self.assertIn("## Variant a=2", md)
        with open(os.path.join(out, "comparison.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
        self.assertEqual({(r["variant"], r["n_a"]) for r in rows}, {("a=1", "3"), ("a=2", "2")})
        self.assertTrue(os.path.isfile(os.path.join(out, "a=2", "fig3b_thermal_bands.png")))

    def test_times_past_the_runs_are_dropped_or_replaced_by_the_end(self):
        synth_runs.write_sweep(self.sweep, seeds=(1, 2), duration=10.0, with_map=False)
        out = os.path.join(self.tmp, "c")
        code, md, err = run_main(self.sweep, "--out", out, "--times", "5,600", "--boot", "200")
        self.assertEqual(code, 0, err)
        self.assertIn("left out: 600 s", md)
        self.assertIn("at 5 s", md)
        code, md, err = run_main(self.sweep, "--out", out, "--boot", "200")   # 120,300,600
        self.assertEqual(code, 0, err)
        self.assertIn("end of the shortest run instead, 10 s", md)
        self.assertIn("at 10 s (CMI+MI − MI+MI = ", md)

    def test_bad_input_exits_3_naming_the_file(self):
        synth_runs.write_sweep(self.sweep, strategies=("mi", "cmi_mi"), seeds=(1,),
                               duration=5.0, with_map=False)
        path = os.path.join(self.sweep, "mi", "seed_001", "entropy.csv")
        with open(path, "a") as f:
            f.write("5.2,26,1,2,3,oops,5,6,7,8\n")
        self.assert_exit_3_naming(path)
        summary = os.path.join(self.sweep, "cmi_mi", "seed_001", "summary.json")
        with open(summary, "w") as f:
            f.write("{not json")
        self.assert_exit_3_naming(summary)

    def assert_exit_3_naming(self, path):
        code, _out, err = run_main(self.sweep, "--out", os.path.join(self.tmp, "c"))
        self.assertEqual(code, 3)
        self.assertIn(path, err)
        self.assertEqual(len(err.strip().splitlines()), 1, err)

    def test_nothing_to_compare_and_usage_exit_2(self):
        code, _o, err = run_main(os.path.join(self.tmp, "missing"))
        self.assertEqual(code, 2, err)
        synth_runs.write_sweep(self.sweep, strategies=("mi",), seeds=(1, 2), duration=5.0,
                               with_map=False)
        code, _o, err = run_main(self.sweep, "--out", os.path.join(self.tmp, "c"))
        self.assertEqual(code, 2)
        self.assertIn("nothing to compare", err)
        code, _o, err = run_main(self.sweep, "--times", "60,-1")
        self.assertEqual(code, 2)
        self.assertIn("--times", err)

    def test_report_embeds_the_markdown(self):
        import report

        synth_runs.write_sweep(self.sweep, strategies=("mi", "mi_mi"), seeds=(1, 2),
                               duration=10.0, with_map=False)
        before = sorted(os.listdir(self.sweep))
        section = report.compare_section(self.sweep)
        self.assertIn("Paper claims", section)
        self.assertNotIn("compare.py failed", section)
        # The page takes the Markdown only: nothing is written into the sweep folder.
        self.assertEqual(sorted(os.listdir(self.sweep)), before)
        out = os.path.join(self.tmp, "report")
        os.makedirs(out)
        with open(report.render(self.sweep, out, trajectories=False, log=io.StringIO()),
                  encoding="utf-8") as f:
            page = f.read()
        self.assertIn("id='stats'", page)       # the final values stay, compare.py follows
        self.assertIn("thermal: CMI+MI &gt; MI+MI", page)


if __name__ == "__main__":
    unittest.main()
