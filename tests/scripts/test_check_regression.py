"""scripts/check_regression.py, tests/scripts/check_regression.sh and scripts/bless_golden.sh."""

import io
import os
import shutil
import subprocess
import sys
import tempfile
import unittest
from contextlib import redirect_stderr, redirect_stdout

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
sys.path.insert(0, HERE)

import check_regression  # noqa: E402
import synth_runs  # noqa: E402

FAKE = os.path.join(HERE, "fake_mmexplore.py")
CHECK_SH = os.path.join(HERE, "check_regression.sh")
BLESS_SH = os.path.join(ROOT, "scripts", "bless_golden.sh")


def run_main(*args):
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = check_regression.main(list(args))
    return code, out.getvalue(), err.getvalue()


def edit_column(path, column, fn, from_row=0):
    """Applies fn(value_text) to `column` in the data rows from `from_row` (0-based) on."""
    with open(path) as f:
        lines = f.read().splitlines()
    header = lines[0].split(",")
    i = header.index(column)
    for k in range(1 + from_row, len(lines)):
        cells = lines[k].split(",")
        cells[i] = fn(cells[i])
        lines[k] = ",".join(cells)
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


class CheckRegressionTest(unittest.TestCase):
    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory()
        self.tmp = self._tmp.name
        self.golden = os.path.join(self.tmp, "golden")
        self.runs = os.path.join(self.tmp, "runs")
        os.makedirs(self.golden)
        for s in ("mi", "mi_mi", "cmi_mi"):
            d = os.path.join(self.runs, s)
            synth_runs.write_run(d, s, 1, duration=20.0, with_map=False)
            shutil.copy(os.path.join(d, "entropy.csv"), os.path.join(self.golden, s + ".csv"))

    def tearDown(self):
        self._tmp.cleanup()

    def entropy(self, s):
        return os.path.join(self.runs, s, "entropy.csv")

    def test_identical_curves_pass(self):
        code, out, err = run_main("--golden", self.golden, "--runs", self.runs)
        self.assertEqual(code, 0, out + err)
        self.assertIn("result: PASS: 3 curves", out)
        self.assertIn("100 frames, 8 columns checked", out)

    def test_shifted_curve_fails_and_says_where_and_by_how_much(self):
        # The thermal gain of cmi_mi grows 2% from frame 50 (t = 10.2 s) on.
        edit_column(self.entropy("cmi_mi"), "thermal_gain", lambda v: f"{float(v) * 1.02:.6f}",
                    from_row=50)
        code, out, _err = run_main("--golden", self.golden, "--runs", self.runs)
        self.assertEqual(code, 1, out)
        self.assertIn("cmi_mi  FAIL", out)
        self.assertIn("mi      PASS", out)
        self.assertIn("thermal_gain: 50 of 100 frames outside |run - golden| <= 1 + 0.001*|golden|",
                      out)
        self.assertIn("first at t=10.200 s (frame 50)", out)
        self.assertIn("worst at t=20.000 s (frame 99)", out)
        self.assertIn("result: FAIL: 1 of 3 curves depart: cmi_mi", out)

    def test_change_within_tolerance_passes_and_tolerance_can_be_tightened(self):
        edit_column(self.entropy("mi"), "spatial_entropy", lambda v: f"{float(v) + 0.5:.6f}")
        code, out, _ = run_main("--golden", self.golden, "--runs", self.runs)
        self.assertEqual(code, 0, out)
        code, out, _ = run_main("--golden", self.golden, "--runs", self.runs,
                                "--tolerance", "spatial_entropy=0.1")
        self.assertEqual(code, 1, out)
        self.assertIn("spatial_entropy: 100 of 100 frames", out)
        self.assertIn("diff +0.5 (allowed 0.1)", out)

    def test_nan_matches_nan_only(self):
        # thermal_rmse is empty for t < 1 s in both: passes (above). A value where golden has
        # none is a departure.
        edit_column(self.entropy("mi_mi"), "thermal_rmse", lambda v: v or "4.0")
        code, out, _ = run_main("--golden", self.golden, "--runs", self.runs)
        self.assertEqual(code, 1, out)
        self.assertIn("thermal_rmse: 4 of 100 frames", out)
        self.assertIn("one of them is NaN", out)

    def test_count_must_match_exactly(self):
        edit_column(self.entropy("mi"), "sources_found", lambda v: "1", from_row=99)
        code, out, _ = run_main("--golden", self.golden, "--runs", self.runs)
        self.assertEqual(code, 1, out)
        self.assertIn("sources_found: 1 of 100 frames", out)

    def test_shorter_run_missing_run_and_unfinished_run_fail(self):
        with open(self.entropy("mi")) as f:
            lines = f.read().splitlines()
        with open(self.entropy("mi"), "w") as f:
            f.write("\n".join(lines[:-5]) + "\n")
        shutil.rmtree(os.path.join(self.runs, "mi_mi"))
        synth_runs.write_run(os.path.join(self.runs, "cmi_mi"), "cmi_mi", 1, 20.0,
                             complete=False, with_map=False)
        code, out, _ = run_main("--golden", self.golden, "--runs", self.runs)
        self.assertEqual(code, 1, out)
        self.assertIn("frames: run has 95 (t 0.200..19.000 s), golden has 100", out)
        self.assertIn("no run output " + self.entropy("mi_mi"), out)
        self.assertIn("\"complete\": false", out)
        self.assertIn("3 of 3 curves depart", out)

    def test_run_of_another_strategy_fails(self):
        synth_runs.write_run(os.path.join(self.runs, "mi"), "cmi_mi", 1, 20.0, with_map=False)
        shutil.copy(self.entropy("cmi_mi"), self.entropy("mi"))
        code, out, _ = run_main("--golden", self.golden, "--runs", self.runs)
        self.assertEqual(code, 1, out)
        self.assertIn("strategy 'cmi_mi', but the golden curve is 'mi'", out)

    def test_malformed_run_output_fails_naming_the_file(self):
        edit_column(self.entropy("mi"), "spatial_gain", lambda v: "oops", from_row=3)
        code, out, _ = run_main("--golden", self.golden, "--runs", self.runs)
        self.assertEqual(code, 1)
        self.assertIn(self.entropy("mi") + ":5: column 'spatial_gain': not a number", out)

    def test_extra_and_unknown_columns(self):
        # A column the runner adds later is not checked unless given a tolerance.
        for path in (os.path.join(self.golden, "mi.csv"), self.entropy("mi")):
            with open(path) as f:
                lines = f.read().splitlines()
            lines = [lines[0] + ",newcol"] + [ln + ",1" for ln in lines[1:]]
            with open(path, "w") as f:
                f.write("\n".join(lines) + "\n")
        edit_column(self.entropy("mi"), "newcol", lambda v: "2")
        code, out, _ = run_main("--golden", self.golden, "--runs", self.runs)
        self.assertEqual(code, 0, out)
        self.assertIn("not checked (no tolerance): newcol", out)
        code, out, _ = run_main("--golden", self.golden, "--runs", self.runs,
                                "--tolerance", "newcol=0.5,0")
        self.assertEqual(code, 1, out)

    def test_usage_errors_exit_2(self):
        empty = os.path.join(self.tmp, "empty")
        os.makedirs(empty)
        code, _, err = run_main("--golden", empty, "--runs", self.runs)
        self.assertEqual(code, 2)
        self.assertIn("no golden curves", err)
        for bad in ("spatial_gain", "spatial_gain=-1", "x=1,2,3", "=1"):
            code, _, err = run_main("--golden", self.golden, "--runs", self.runs,
                                    "--tolerance", bad)
            self.assertEqual(code, 2, bad)
            self.assertIn("--tolerance", err)
        with open(os.path.join(self.golden, "mi.csv"), "w") as f:
            f.write("t,frame\n1,0\n0.5,1\n")
        code, _, err = run_main("--golden", self.golden, "--runs", self.runs)
        self.assertEqual(code, 2)
        self.assertIn("golden curve", err)


class RegressionScriptsTest(unittest.TestCase):
    """check_regression.sh and bless_golden.sh with a fake build folder and golden folder."""

    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory()
        self.tmp = self._tmp.name
        self.build = os.path.join(self.tmp, "build")
        os.makedirs(os.path.join(self.build, "apps"))
        os.symlink(FAKE, os.path.join(self.build, "apps", "mmexplore"))
        self.golden = os.path.join(self.tmp, "golden")
        os.makedirs(self.golden)
        with open(os.path.join(self.golden, "regression.env"), "w") as f:
            f.write('MMX_REG_STRATEGIES="mi cmi_mi"\nMMX_REG_SEED=3\nMMX_REG_DURATION=4\n'
                    'MMX_REG_CONFIG=""\nMMX_REG_SETS=(a.b=1)\nMMX_REG_TIMEOUT=60\n')
        self.env = dict(os.environ, MMX_GOLDEN_DIR=self.golden, TMPDIR=self.tmp)

    def tearDown(self):
        self._tmp.cleanup()

    def sh(self, script, build, **env):
        e = dict(self.env, **{k: str(v) for k, v in env.items()})
        return subprocess.run(["bash", script, build], env=e, capture_output=True, text=True,
                              timeout=120, cwd=self.tmp)

    def test_skips_without_a_run_subcommand(self):
        nobuild = os.path.join(self.tmp, "nobuild")
        r = self.sh(CHECK_SH, nobuild)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("SKIPPED", r.stdout)
        # An executable without `run` (the skeleton's) is skipped too.
        os.makedirs(os.path.join(nobuild, "apps"))
        stub = os.path.join(nobuild, "apps", "mmexplore")
        with open(stub, "w") as f:
            f.write("#!/usr/bin/env bash\necho 'mmexplore 0.1.0 (abc)'\n")
        os.chmod(stub, 0o755)
        r = self.sh(CHECK_SH, nobuild)
        self.assertEqual(r.returncode, 0)
        self.assertIn("SKIPPED", r.stdout)
        self.assertIn("no 'run' subcommand", r.stdout)

    def test_skips_without_golden_curves(self):
        r = self.sh(CHECK_SH, self.build)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("SKIPPED: no golden curves", r.stdout)

    def test_bless_then_check_passes_and_a_regression_fails(self):
        r = self.sh(BLESS_SH, self.build)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertEqual(sorted(os.listdir(self.golden)),
                         ["PROVENANCE", "cmi_mi.csv", "mi.csv", "regression.env"])
        with open(os.path.join(self.golden, "PROVENANCE")) as f:
            prov = f.read()
        self.assertIn("seed: 3", prov)
        self.assertIn("duration_s: 4", prov)
        self.assertIn("sets: a.b=1", prov)
        with open(os.path.join(self.golden, "mi.csv")) as f:
            self.assertEqual(len(f.read().splitlines()), 1 + 20)  # 0.2 .. 4.0 s

        r = self.sh(CHECK_SH, self.build)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("result: PASS: 2 curves", r.stdout)
        self.assertIn("--seed 3 --duration 4 --out", r.stdout)
        self.assertIn("--set a.b=1", r.stdout)
        self.assertEqual([n for n in os.listdir(self.tmp) if n.startswith("mmx-")], [])

        r = self.sh(CHECK_SH, self.build, FAKE_THERMAL_SCALE=1.05)
        self.assertEqual(r.returncode, 1, r.stdout)
        self.assertIn("thermal_gain", r.stdout)
        self.assertIn("run folders kept in", r.stdout)
        self.assertIn("bless_golden.sh", r.stdout)

        # Re-blessing shows what changes, then the check passes on the new behaviour.
        r = self.sh(BLESS_SH, self.build, FAKE_THERMAL_SCALE=1.05)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("FAIL", r.stdout)
        r = self.sh(CHECK_SH, self.build, FAKE_THERMAL_SCALE=1.05)
        self.assertEqual(r.returncode, 0, r.stdout)

    def test_a_failing_run_fails_the_check(self):
        self.assertEqual(self.sh(BLESS_SH, self.build).returncode, 0)
        r = self.sh(CHECK_SH, self.build, FAKE_FAIL_SEED=3)
        self.assertEqual(r.returncode, 1, r.stdout)
        self.assertIn("run mi failed (exit 1)", r.stdout)
        self.assertIn("simulated runtime failure", r.stdout)

    def test_bless_refuses_without_runner(self):
        r = self.sh(BLESS_SH, os.path.join(self.tmp, "nobuild"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("no 'run' subcommand", r.stderr)


if __name__ == "__main__":
    unittest.main()
