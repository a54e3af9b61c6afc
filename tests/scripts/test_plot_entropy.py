"""scripts/plot_entropy.py: the common-grid mean, the figures, the documented errors."""

import csv
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SCRIPT = os.path.join(ROOT, "scripts", "plot_entropy.py")
sys.path.insert(0, os.path.join(ROOT, "scripts"))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402

import plot_entropy  # noqa: E402
import synth_runs  # noqa: E402


def run_main(*args):
    return synth_runs.capture_main(plot_entropy.main, args)


class CommonGridTest(unittest.TestCase):
    def test_mean_of_offset_samplings_on_the_common_span(self):
        # y = 2t sampled at 0.2 s from 0.2 to 10; y = 4t + 1 sampled at 0.1 s from 0 to 8.
        t1 = np.round(np.arange(1, 51) * 0.2, 9)
        t2 = np.round(np.arange(0, 81) * 0.1, 9)
        grid, mean = plot_entropy.mean_curve([(t1, 2 * t1), (t2, 4 * t2 + 1)], step=0.2)
        self.assertAlmostEqual(grid[0], 0.2)      # the later start
        self.assertAlmostEqual(grid[-1], 8.0)     # the earlier end
        np.testing.assert_allclose(np.diff(grid), 0.2)
        np.testing.assert_allclose(mean, 3 * grid + 0.5, rtol=0, atol=1e-9)

    def test_default_step_is_the_median_spacing(self):
        t = np.array([0.0, 1.0, 2.0, 3.0])
        grid, values = plot_entropy.common_grid([(t, t), (t, 3 * t)])
        np.testing.assert_allclose(grid, t)
        np.testing.assert_allclose(values.mean(axis=0), 2 * t)

    def test_nan_samples_are_left_out(self):
        t = np.array([0.0, 1.0, 2.0])
        grid, mean = plot_entropy.mean_curve([(t, np.array([np.nan, 1.0, 3.0])),
                                              (t, np.array([0.0, 1.0, 1.0]))])
        # Curve 1 has nothing at t=0: the mean there is curve 2's alone.
        np.testing.assert_allclose(mean, [0.0, 1.0, 2.0])

    def test_synthetic_sweep_mean_matches_direct_mean(self):
        with tempfile.TemporaryDirectory() as tmp:
            rows = [synth_runs.write_run(os.path.join(tmp, f"r{s}"), "cmi_mi", s, 10.0,
                                         with_map=False) for s in (1, 2, 3)]
            tables = [plot_entropy.mmx_runs.read_entropy(os.path.join(tmp, f"r{s}"))
                      for s in (1, 2, 3)]
        grid, mean = plot_entropy.mean_curve([(t["t"], t["thermal_gain"]) for t in tables])
        direct = np.mean([[r[5] for r in rr] for rr in rows], axis=0)
        np.testing.assert_allclose(grid, [r[0] for r in rows[0]])
        np.testing.assert_allclose(mean, direct, rtol=1e-6)


class FiguresTest(synth_runs.SweepCase):
    def test_writes_every_figure_and_the_means(self):
        synth_runs.write_sweep(self.sweep, seeds=(1, 2), duration=30.0, with_map=False,
                               extra_column=True)
        # An unfinished run is skipped with a note.
        synth_runs.write_run(os.path.join(self.sweep, "mi", "seed_003"), "mi", 3, 5.0,
                             complete=False, with_map=False)
        code, out, err = run_main(self.sweep)
        self.assertEqual(code, 0, err)
        self.assertIn("skipping", err)
        self.assertIn("seed_003", err)
        plots = os.path.join(self.sweep, "plots")
        for stem in ("fig3a_spatial", "fig3b_thermal", "coverage", "people_found"):
            for ext in ("png", "pdf"):
                path = os.path.join(plots, f"{stem}.{ext}")
                self.assertGreater(os.path.getsize(path), 5000, path)
            with open(os.path.join(plots, f"{stem}.png"), "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
            with open(os.path.join(plots, f"{stem}.pdf"), "rb") as f:
                data = f.read()
            self.assertTrue(data.startswith(b"%PDF-") and b"%%EOF" in data[-32:], stem)
        with open(os.path.join(plots, "mean_curves.csv")) as f:
            rows = list(csv.DictReader(f))
        final = [r for r in rows if r["strategy"] == "mi" and r["column"] == "spatial_gain"][-1]
        expected = np.mean([synth_runs.entropy_rows("mi", s, 30.0)[0][-1][4] for s in (1, 2)])
        self.assertAlmostEqual(float(final["t"]), 30.0, places=3)
        self.assertAlmostEqual(float(final["mean"]), expected, delta=1e-3)
        self.assertIn("CMI+MI", out)

    def test_grid_variants_get_their_own_folder(self):
        for v in ("a=1", "a=2"):
            for s in ("mi", "cmi_mi"):
                synth_runs.write_run(os.path.join(self.sweep, s, f"seed_001__{v}"), s, 1, 5.0,
                                     with_map=False)
        code, _out, err = run_main(self.sweep, "--out", os.path.join(self.tmp, "p"))
        self.assertEqual(code, 0, err)
        for v in ("a=1", "a=2"):
            self.assertTrue(os.path.exists(os.path.join(self.tmp, "p", v, "fig3a_spatial.png")))

    def test_empty_and_missing_folders_exit_2(self):
        os.makedirs(self.sweep)
        code, _out, err = run_main(self.sweep)
        self.assertEqual(code, 2)
        self.assertIn("no run folders", err)
        code, _out, err = run_main(os.path.join(self.tmp, "nonexistent"))
        self.assertEqual(code, 2)
        self.assertIn("not a folder", err)

    def test_only_unfinished_runs_exit_2_unless_asked(self):
        synth_runs.write_run(os.path.join(self.sweep, "mi", "seed_001"), "mi", 1, 5.0,
                             complete=False, with_map=False)
        code, _out, err = run_main(self.sweep)
        self.assertEqual(code, 2)
        self.assertIn("--include-incomplete", err)
        code, _out, err = run_main(self.sweep, "--include-incomplete")
        self.assertEqual(code, 0, err)

    def test_malformed_files_exit_3_naming_the_file(self):
        d = os.path.join(self.sweep, "mi", "seed_001")
        synth_runs.write_run(d, "mi", 1, 5.0, with_map=False)
        path = os.path.join(d, "entropy.csv")
        with open(path) as f:
            lines = f.read().splitlines()
        lines[0] = lines[0].replace("thermal_gain", "thermal_gian")
        with open(path, "w") as f:
            f.write("\n".join(lines) + "\n")
        code, _out, err = run_main(self.sweep)
        self.assertEqual(code, 3)
        self.assertIn(path + ":1: missing column(s) thermal_gain", err)

        synth_runs.write_run(d, "mi", 1, 5.0, with_map=False)
        with open(os.path.join(d, "summary.json"), "w") as f:
            f.write('{"strategy": "mi", "seed": 1, "complete": true,')
        code, _out, err = run_main(self.sweep)
        self.assertEqual(code, 3)
        self.assertIn(os.path.join(d, "summary.json") + ": not valid JSON", err)

    def test_command_line_uses_debian_python(self):
        synth_runs.write_run(os.path.join(self.sweep, "mi", "seed_001"), "mi", 1, 3.0,
                             with_map=False)
        r = subprocess.run([SCRIPT, self.sweep, "--out", os.path.join(self.tmp, "o")],
                           capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(os.path.exists(os.path.join(self.tmp, "o", "fig3b_thermal.pdf")))


if __name__ == "__main__":
    unittest.main()
