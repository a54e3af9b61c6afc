"""scripts/sweep.sh and scripts/sweep_slurm.sh with a fake runner (MMX_RUNNER) and fake sbatch."""

import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SWEEP = os.path.join(ROOT, "scripts", "sweep.sh")
SLURM = os.path.join(ROOT, "scripts", "sweep_slurm.sh")
FAKE = os.path.join(HERE, "fake_mmexplore.py")


@unittest.skipUnless(shutil.which("parallel"), "GNU parallel is not installed")
class SweepTest(unittest.TestCase):
    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory()
        self.tmp = self._tmp.name
        self.sweep = os.path.join(self.tmp, "sweep")
        self.log = os.path.join(self.tmp, "calls.jsonl")

    def tearDown(self):
        self._tmp.cleanup()

    def run_sweep(self, *args, **env):
        e = dict(os.environ, MMX_RUNNER=FAKE, FAKE_LOG=self.log)
        e.update({k: str(v) for k, v in env.items()})
        return subprocess.run(["bash", SWEEP, "--out", self.sweep, *args], env=e, cwd=self.tmp,
                              capture_output=True, text=True, timeout=120)

    def calls(self, only_runs=True):
        """The runner's command lines since the last call (`run` ones alone by default)."""
        if not os.path.exists(self.log):
            return []
        with open(self.log) as f:
            calls = [json.loads(line) for line in f]
        os.remove(self.log)
        return [c for c in calls if c[0] == "run"] if only_runs else calls

    @staticmethod
    def out_of(call):
        return call[call.index("--out") + 1]

    def test_runs_then_skips_complete_and_forces_unfinished(self):
        args = ("--strategies", "mi,cmi_mi", "--seeds", "1-3", "--duration", "2", "-j", "2")
        r = self.run_sweep(*args)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("6 runs: 6 done, 0 skipped", r.stdout)
        calls = self.calls()
        self.assertEqual(len(calls), 6)
        self.assertTrue(all("--force" not in c for c in calls))
        self.assertTrue(all(c[c.index("--duration") + 1] == "2" for c in calls))
        for s in ("mi", "cmi_mi"):
            for seed in (1, 2, 3):
                d = os.path.join(self.sweep, s, f"seed_{seed:03d}")
                with open(os.path.join(d, "summary.json")) as f:
                    self.assertTrue(json.load(f)["complete"])
                self.assertTrue(os.path.exists(os.path.join(self.sweep, "logs", s,
                                                            f"seed_{seed:03d}.log")))
        self.assertTrue(os.path.exists(os.path.join(self.sweep, "joblog.tsv")))

        # Again: everything complete, the runner is not called.
        r = self.run_sweep(*args)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("6 runs: 0 done, 6 skipped", r.stdout)
        self.assertEqual(self.calls(), [])

        # An unfinished run (complete: false) and a folder without summary.json are re-run
        # with --force; the others are skipped.
        with open(os.path.join(self.sweep, "mi", "seed_002", "summary.json"), "w") as f:
            json.dump({"strategy": "mi", "seed": 2, "complete": False}, f)
        os.remove(os.path.join(self.sweep, "cmi_mi", "seed_003", "summary.json"))
        r = self.run_sweep(*args)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("6 runs: 2 done, 4 skipped", r.stdout)
        calls = self.calls()
        self.assertEqual(sorted(self.out_of(c) for c in calls),
                         [os.path.join(self.sweep, "cmi_mi", "seed_003"),
                          os.path.join(self.sweep, "mi", "seed_002")])
        self.assertTrue(all("--force" in c for c in calls))

    @unittest.skipUnless(shutil.which("script"), "util-linux script is not installed")
    def test_progress_bar_on_a_terminal_only(self):
        args = ("--strategies", "mi", "--seeds", "1-3", "--duration", "2", "--no-validate")
        r = self.run_sweep(*args)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertNotIn("100%", r.stdout + r.stderr)  # a log: the per-run lines alone
        shutil.rmtree(self.sweep)
        # The same under a pseudo-terminal (script(1)): GNU parallel's bar, done/total and ETA.
        cmd = " ".join(["bash", SWEEP, "--out", self.sweep, *args])
        e = dict(os.environ, MMX_RUNNER=FAKE, FAKE_LOG=self.log)
        t = subprocess.run(["script", "-qec", cmd, "/dev/null"], env=e, cwd=self.tmp,
                           capture_output=True, text=True, timeout=120)
        self.assertEqual(t.returncode, 0, t.stdout + t.stderr)
        self.assertIn("100% 3:0=0s", t.stdout.replace("\r", "\n"))

    def test_failed_run_gives_exit_1_and_is_named(self):
        r = self.run_sweep("--strategies", "mi_mi", "--seeds", "1-3", "-j", "1",
                           FAKE_FAIL_SEED=2)
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        self.assertIn("3 runs: 2 done, 0 skipped (already complete), 1 failed", r.stdout)
        self.assertIn("failed: mi_mi/seed_002 (exit 1)", r.stdout)
        with open(os.path.join(self.sweep, "logs", "mi_mi", "seed_002.log")) as f:
            self.assertIn("simulated runtime failure", f.read())
        # The failed run left a folder without summary.json: the re-run forces it.
        self.calls()
        r = self.run_sweep("--strategies", "mi_mi", "--seeds", "1-3")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        calls = self.calls()
        self.assertEqual(len(calls), 1)
        self.assertIn("--force", calls[0])

    def test_sshloginfile_is_passed_to_parallel(self):
        # ':' is this machine in GNU parallel's sshlogin syntax: the joblog names the host.
        hosts = os.path.join(self.tmp, "hosts.txt")
        with open(hosts, "w") as f:
            f.write("2/:\n")
        r = self.run_sweep("--strategies", "mi", "--seeds", "1-2", "--sshloginfile", hosts)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        with open(os.path.join(self.sweep, "joblog.tsv")) as f:
            rows = [line.split("\t") for line in f.read().splitlines()[1:]]
        self.assertEqual(sorted(row[1] for row in rows), [":", ":"])
        r = self.run_sweep("--seeds", "1", "--sshloginfile", os.path.join(self.tmp, "none"))
        self.assertEqual(r.returncode, 2)

    def test_interrupted_run_gives_exit_130(self):
        r = self.run_sweep("--strategies", "mi", "--seeds", "1-2", FAKE_INTERRUPT_SEED=1)
        self.assertEqual(r.returncode, 130, r.stdout + r.stderr)
        self.assertIn("1 interrupted", r.stdout)

    def test_ctrl_c_terminates_runs_which_resume_on_the_next_sweep(self):
        # A runner that waits for a signal, then writes "complete": false and exits 130.
        fake = os.path.join(self.tmp, "slow.sh")
        with open(fake, "w") as f:
            f.write("#!/usr/bin/env bash\nwhile [ $# -gt 0 ]; do [ \"$1\" = --out ] && out=$2; "
                    "shift; done\nmkdir -p \"$out\"\ngot=\"\"\ntrap got=1 INT TERM\n"
                    "for i in $(seq 100); do sleep 0.1; [ -n \"$got\" ] && break; done\n"
                    "echo '{\"complete\": false}' > \"$out/summary.json\"\nexit 130\n")
        os.chmod(fake, 0o755)
        p = subprocess.Popen(["bash", SWEEP, "--out", self.sweep, "--strategies", "mi",
                              "--seeds", "1-3", "-j", "2", "--runner", fake, "--no-validate"],
                             start_new_session=True, stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True, cwd=self.tmp)
        deadline = time.time() + 20
        while time.time() < deadline and not all(
                os.path.isdir(os.path.join(self.sweep, "mi", f"seed_00{i}")) for i in (1, 2)):
            time.sleep(0.1)
        time.sleep(0.3)
        os.killpg(p.pid, signal.SIGINT)   # what Ctrl-C does to the foreground group
        out, _ = p.communicate(timeout=30)
        self.assertEqual(p.returncode, 130, out)
        self.assertIn("2 interrupted, 1 not run", out)
        self.assertIn("interrupted (unfinished): mi/seed_001", out)
        r = self.run_sweep("--strategies", "mi", "--seeds", "1-3")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        calls = self.calls()
        self.assertEqual(len(calls), 3)
        self.assertEqual(sum("--force" in c for c in calls), 2)

    def test_runner_exit_0_without_complete_summary_is_a_failure(self):
        fake = os.path.join(self.tmp, "liar.sh")
        with open(fake, "w") as f:
            f.write("#!/usr/bin/env bash\nexit 0\n")
        os.chmod(fake, 0o755)
        r = self.run_sweep("--strategies", "mi", "--seeds", "1", "--runner", fake)
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        with open(os.path.join(self.sweep, "logs", "mi", "seed_001.log")) as f:
            self.assertIn("not \"complete\": true", f.read())

    def test_dry_run_prints_the_list_and_runs_nothing(self):
        r = self.run_sweep("--strategies", "cmi_mi", "--seeds", "1,2", "--grid",
                           "map.resolution=0.1,0.05", "--set", "planner.depth=2", "--dry-run")
        self.assertEqual(r.returncode, 0, r.stderr)
        lines = r.stdout.strip().splitlines()
        self.assertEqual(len(lines), 4)
        self.assertTrue(lines[0].startswith("run    cmi_mi/seed_001__map.resolution=0.1\t"))
        self.assertIn("--set planner.depth=2 --set map.resolution=0.1 --out", lines[0])
        self.assertIn("4 to run", r.stderr)
        self.assertFalse(os.path.exists(self.sweep))
        self.assertEqual(self.calls(), [])

    def test_usage_errors_exit_2(self):
        for args in (("--strategies", "greedy"), ("--seeds", "x"), ("--bogus",),
                     ("--grid", "a"), ("--threads", "0"), ("--config", "/nonexistent.yaml")):
            r = self.run_sweep(*args)
            self.assertIn(r.returncode, (2, 3), (args, r.stdout, r.stderr))
            self.assertTrue(r.stderr.strip(), args)
        r = subprocess.run(["bash", SWEEP, "--seeds", "1"], capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertIn("--out", r.stderr)
        r = self.run_sweep("--seeds", "1", "--runner", os.path.join(self.tmp, "missing"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("not an executable", r.stderr)

    def test_a_config_that_does_not_validate_stops_before_any_run(self):
        r = self.run_sweep("--strategies", "mi", "--seeds", "1-3", "--grid",
                           "bogus.key=1,2")
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        self.assertIn("unknown key 'bogus.key'", r.stderr)
        self.assertIn("mi/seed_001__bogus.key=1", r.stderr)
        calls = self.calls(only_runs=False)
        self.assertEqual([c[0] for c in calls], ["validate"])
        self.assertFalse(os.path.exists(os.path.join(self.sweep, "runs.tsv")))
        # Each distinct --set combination is validated once, with the --config given.
        cfg = os.path.join(self.tmp, "c.yaml")
        open(cfg, "w").close()
        r = self.run_sweep("--strategies", "mi,cmi_mi", "--seeds", "1-2", "--grid", "a=1,2",
                           "--config", cfg, "--list")
        self.assertEqual(r.returncode, 0, r.stderr)
        calls = self.calls(only_runs=False)
        self.assertEqual(calls, [["validate", "--config", cfg, "--set", "a=1"],
                                 ["validate", "--config", cfg, "--set", "a=2"]])
        r = self.run_sweep("--seeds", "1", "--set", "bogus=1", "--no-validate", "--list")
        self.assertEqual(r.returncode, 0, r.stderr)

    def test_status(self):
        self.run_sweep("--strategies", "mi", "--seeds", "1-2", "--list")
        r = self.run_sweep("--status")
        self.assertEqual(r.returncode, 1)
        self.assertIn("0 complete, 0 unfinished, 2 not started", r.stdout)
        self.run_sweep("--strategies", "mi", "--seeds", "1-2")
        r = self.run_sweep("--status")
        self.assertEqual(r.returncode, 0, r.stdout)


class SlurmTest(unittest.TestCase):
    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory()
        self.tmp = self._tmp.name
        self.sweep = os.path.join(self.tmp, "sweep")
        self.bin = os.path.join(self.tmp, "bin")
        os.makedirs(self.bin)
        self.sbatch_log = os.path.join(self.tmp, "sbatch.log")
        with open(os.path.join(self.bin, "sbatch"), "w") as f:
            f.write(f"#!/usr/bin/env bash\necho \"$*\" >> {self.sbatch_log}\necho Submitted\n")
        os.chmod(os.path.join(self.bin, "sbatch"), 0o755)
        self.env = dict(os.environ, MMX_RUNNER=FAKE, PATH=self.bin + os.pathsep +
                        os.environ["PATH"])
        self.env.pop("SLURM_ARRAY_TASK_ID", None)
        r = subprocess.run(["bash", SWEEP, "--out", self.sweep, "--list", "--strategies",
                            "mi,mi_mi", "--seeds", "1-3", "--duration", "2"], env=self.env,
                           cwd=self.tmp, capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(len(r.stdout.strip().splitlines()), 6)

    def tearDown(self):
        self._tmp.cleanup()

    def slurm(self, *args, **env):
        e = dict(self.env, **{k: str(v) for k, v in env.items()})
        return subprocess.run(["bash", SLURM, self.sweep, *args], env=e, cwd=self.tmp,
                              capture_output=True, text=True, timeout=60)

    def test_array_task_runs_its_line_with_the_skip_rule(self):
        r = self.slurm(SLURM_ARRAY_TASK_ID=5)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("done    mi_mi/seed_002", r.stdout)
        self.assertTrue(os.path.exists(os.path.join(self.sweep, "mi_mi", "seed_002",
                                                    "summary.json")))
        r = self.slurm(SLURM_ARRAY_TASK_ID=5)
        self.assertIn("skipped mi_mi/seed_002 (complete)", r.stdout)
        r = self.slurm(SLURM_ARRAY_TASK_ID=9)
        self.assertEqual(r.returncode, 2)

    def test_array_task_failure_is_its_exit_code(self):
        r = self.slurm(SLURM_ARRAY_TASK_ID=1, FAKE_FAIL_SEED=1)
        self.assertEqual(r.returncode, 1)

    def test_submission_holds_only_unfinished_runs(self):
        self.slurm(SLURM_ARRAY_TASK_ID=2)
        self.slurm(SLURM_ARRAY_TASK_ID=3)
        r = self.slurm("--partition=cpu", MMX_ARRAY_LIMIT=2)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        with open(self.sbatch_log) as f:
            line = f.read().strip()
        self.assertTrue(line.startswith("--array=1,4-6%2 --chdir="), line)
        self.assertIn("--partition=cpu", line)
        self.assertTrue(line.endswith(f"{SLURM} {self.sweep}"), line)

    def test_nothing_to_submit_and_missing_list(self):
        for i in range(1, 7):
            self.slurm(SLURM_ARRAY_TASK_ID=i)
        r = self.slurm()
        self.assertEqual(r.returncode, 0)
        self.assertIn("nothing to submit", r.stdout)
        self.assertFalse(os.path.exists(self.sbatch_log))
        r = subprocess.run(["bash", SLURM, os.path.join(self.tmp, "nope")], env=self.env,
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertIn("runs.tsv not found", r.stderr)


if __name__ == "__main__":
    unittest.main()
