"""scripts/results_table.py: medians, the found counts and the excluded runs, by hand."""

import json
import os
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
sys.path.insert(0, HERE)

import results_table  # noqa: E402
import synth_runs  # noqa: E402


def summary(strategy, seed, spatial, thermal, found_people, all_found_t, complete=True,
            crashed=False):
    people = [{"kind": "person", "name": f"p{i}", "first_found_t": 10.0 * (i + 1)
               if i < found_people else None} for i in range(2)]
    radiator = {"kind": "radiator", "name": "r", "first_found_t": 5.0}
    return {
        "strategy": strategy, "seed": seed, "complete": complete, "crashed": crashed,
        "final": {"spatial_gain": spatial, "thermal_gain": thermal, "surface_coverage": 0.9,
                  "thermal_coverage": 0.5, "thermal_within_2sigma": 0.6, "thermal_nees": 100.0},
        "sources": people + [radiator], "all_found_t": all_found_t, "global_moves": 10 + seed,
        "wall_seconds": 20.0 + seed,
    }


class ResultsTableTest(synth_runs.SweepCase):
    def write(self, s):
        d = os.path.join(self.sweep, s["strategy"], f"seed_{s['seed']:03d}")
        os.makedirs(d)
        with open(os.path.join(d, "summary.json"), "w") as f:
            json.dump(s, f)

    def test_medians_found_counts_and_excluded_runs(self):
        self.write(summary("cmi_mi", 1, 100.0, 10.0, 2, 30.0))
        self.write(summary("cmi_mi", 2, 300.0, 30.0, 1, None))
        self.write(summary("cmi_mi", 3, 200.0, 20.0, 2, 50.0))
        # Neither a crashed nor an unfinished run enters a median.
        self.write(summary("cmi_mi", 4, 9e9, 9e9, 0, None, crashed=True))
        self.write(summary("cmi_mi", 5, 9e9, 9e9, 0, None, complete=False))
        self.write(summary("mi", 1, 50.0, 5.0, 0, None))
        code, out, err = synth_runs.capture_main(results_table.main, [self.sweep])
        self.assertEqual(code, 0, err)
        lines = out.strip().splitlines()
        self.assertEqual(len(lines), 4)  # header, rule, mi, cmi_mi (in that order)
        mi = [c.strip() for c in lines[2].strip("|").split("|")]
        cmi = [c.strip() for c in lines[3].strip("|").split("|")]
        self.assertEqual(mi[0], "`mi`")
        self.assertEqual(cmi[:8], ["`cmi_mi`", "5", "3", "1", "200", "20", "0.900", "0.500"])
        self.assertEqual(cmi[8], "3.0 of 3")   # sources found: 3, 2, 3
        self.assertEqual(cmi[9], "2.0 of 2")   # people found: 2, 1, 2
        self.assertEqual(cmi[10], "2 of 3")    # runs that found both people
        self.assertEqual(cmi[11], "40 s (2 runs)")
        self.assertEqual(cmi[14:], ["12", "22.0"])  # seeds 1-3: 11-13 moves, 21-23 s
        self.assertEqual(mi[11], "never")

    def test_an_empty_folder_is_an_error(self):
        os.makedirs(self.sweep)
        code, _, err = synth_runs.capture_main(results_table.main, [self.sweep])
        self.assertEqual(code, 2)
        self.assertIn("no summary.json", err)


if __name__ == "__main__":
    unittest.main()
