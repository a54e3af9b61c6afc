"""scripts/safety_summary.py: one row per sweep and strategy with the safety events, the exit
status says whether any run crashed, was pinned, braked in an emergency stop or came closer
than its safety margin, and the surface cells the map held clear for flight are shown where
the runs report them."""

import json
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SCRIPT = os.path.join(ROOT, "scripts", "safety_summary.py")


def write_summary(run_dir, strategy, seed, crashed=False, clear=None, pinned=0.0, stops=0,
                  min_clearance=None, checked=None):
    os.makedirs(run_dir, exist_ok=True)
    s = {"strategy": strategy, "seed": seed, "complete": not crashed, "crashed": crashed,
         "sim_seconds": 600.0, "recoveries": 1, "emergency_stops": stops, "fallbacks": 0,
         "pinned_seconds": pinned, "longest_pinned_seconds": pinned,
         "min_clearance": 0.1 + seed / 100 if min_clearance is None else min_clearance,
         "max_tracking_error": 0.01, "global_moves": 3, "final": {"surface_coverage": 0.9},
         "config": {"feasibility": {"safety_margin": 0.05}}}
    if clear is not None:
        s["surface_cells_clear_max"] = clear
    if checked is not None:
        s["checked_stops"], s["checked_stops_no_nearer"] = checked
    with open(os.path.join(run_dir, "summary.json"), "w") as f:
        json.dump(s, f)


def run(*args):
    p = subprocess.run([sys.executable, SCRIPT, *args], capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


class SafetySummary(unittest.TestCase):
    def test_rows_counts_and_clear_cells(self):
        with tempfile.TemporaryDirectory() as d:
            for seed, clear in ((1, 10), (2, 30), (3, 20)):
                write_summary(os.path.join(d, "mi", f"seed_{seed:03d}"), "mi", seed, clear=clear,
                              stops=2, checked=(seed, 1))
            for seed in (1, 2):  # older runs: no surface_cells_clear_max
                write_summary(os.path.join(d, "cmi_mi", f"seed_{seed:03d}"), "cmi_mi", seed)
            md = os.path.join(d, "safety.md")
            code, out, err = run(d, "--markdown", md, "--allow-emergency-stops")
            self.assertEqual(code, 0, err)
            self.assertIn("emergency stops: ", err)  # counted and named, not failed
            with open(md) as f:
                rows = {line.split("|")[2].strip(): [c.strip() for c in line.split("|")[1:-1]]
                        for line in f if line.startswith("| ") and "strategy" not in line}
            self.assertEqual(rows["mi"][2], "3")              # runs
            self.assertEqual(rows["mi"][7], "6")              # emergency stops summed
            self.assertEqual(rows["mi"][8], "6 (3)")          # checked stops (no nearer)
            self.assertEqual(rows["cmi_mi"][8], "-")          # older runs: not counted
            self.assertEqual(rows["mi"][12], "0.110 / 0.120")  # min_clearance min / median
            self.assertEqual(rows["mi"][-1], "20 / 30")        # clear cells median / max
            self.assertEqual(rows["cmi_mi"][-1], "-")

    def test_a_crash_or_a_pinned_run_fails(self):
        with tempfile.TemporaryDirectory() as d:
            write_summary(os.path.join(d, "mi", "seed_001"), "mi", 1)
            write_summary(os.path.join(d, "mi", "seed_002"), "mi", 2, crashed=True)
            code, _, err = run(d)
            self.assertEqual(code, 1)
            self.assertIn("crashed: ", err)
        with tempfile.TemporaryDirectory() as d:
            write_summary(os.path.join(d, "mi", "seed_001"), "mi", 1, pinned=120.0)
            code, _, err = run(d)
            self.assertEqual(code, 1)
            self.assertIn("pinned: ", err)

    def test_an_emergency_stop_or_a_clearance_below_the_margin_fails(self):
        # A brake that no feasibility check covered is no flight to accept, whatever clearance
        # it kept; nor is a true vehicle that came within the margin the planner plans with.
        with tempfile.TemporaryDirectory() as d:
            write_summary(os.path.join(d, "mi", "seed_001"), "mi", 1)
            self.assertEqual(run(d)[0], 0)
            write_summary(os.path.join(d, "mi", "seed_002"), "mi", 2, stops=1)
            code, _, err = run(d)
            self.assertEqual(code, 1)
            self.assertIn("emergency stops: ", err)
            self.assertIn("seed_002 (1)", err)
            self.assertEqual(run(d, "--allow-emergency-stops")[0], 0)
        with tempfile.TemporaryDirectory() as d:
            write_summary(os.path.join(d, "mi", "seed_001"), "mi", 1, min_clearance=0.04)
            code, _, err = run(d)
            self.assertEqual(code, 1)
            self.assertIn("below the safety margin", err)


if __name__ == "__main__":
    unittest.main()
