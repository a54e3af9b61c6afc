"""scripts/ablation.py: the 2 x 2 cells read from each run's resolved config, the effects as
differences of medians (checked against numpy on the same synthetic runs), missing cells."""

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

import ablation  # noqa: E402
import synth_runs  # noqa: E402


def make_sweep(root, cells, seeds=range(1, 6)):
    """Synthetic runs named as sweep.sh names a --grid sweep; the association in the config."""
    for strategy, assoc in cells:
        for seed in seeds:
            d = os.path.join(root, strategy, f"seed_{seed:03d}__map.thermal_association={assoc}")
            # A different curve per cell: the seed offset stands for the association.
            synth_runs.write_run(d, strategy, seed + (100 if assoc == "dependent" else 0),
                                 duration=60.0, with_map=False)
            path = os.path.join(d, "summary.json")
            with open(path) as f:
                s = json.load(f)
            s["seed"] = seed
            s["config"] = {"map": {"thermal_association": assoc}}
            with open(path, "w") as f:
                json.dump(s, f)


class AblationTest(unittest.TestCase):
    def test_cells_and_effects(self):
        with tempfile.TemporaryDirectory() as root:
            cells = [(s, a) for s in ablation.TERMS for a in ablation.ASSOCIATIONS]
            make_sweep(root, cells)
            out = os.path.join(root, "ablation.md")
            code, text, _err = synth_runs.capture_main(
                ablation.main, [root, "--out", out, "--times", "60", "--boot", "200"])
            self.assertEqual(code, 0)
            with open(out) as f:
                self.assertEqual(f.read(), text)  # the page, as printed
            self.assertIn("mi_mi x first_occupied: 5", text)
            # The thermal-gain term effect under first_occupied, against numpy.
            final = {}
            for s, a in cells:
                vals = []
                for seed in range(1, 6):
                    rows, _ = synth_runs.entropy_rows(
                        s, seed + (100 if a == "dependent" else 0), 60.0)
                    vals.append(rows[-1][5])
                final[(s, a)] = np.median(vals)
            diff = final[("cmi_mi", "first_occupied")] - final[("mi_mi", "first_occupied")]
            row = [ln for ln in text.splitlines()
                   if ln.startswith("| planner term (cmi_mi - mi_mi), first_occupied")][0]
            self.assertEqual(row.split("|")[2].strip(), f"{diff:,.0f}")
            # Same input, same bytes.
            code2, text2, _ = synth_runs.capture_main(
                ablation.main, [root, "--times", "60", "--boot", "200"])
            self.assertEqual(text2, text)

    def test_a_missing_cell_is_a_usage_error(self):
        with tempfile.TemporaryDirectory() as root:
            make_sweep(root, [("mi_mi", "first_occupied"), ("cmi_mi", "dependent")])
            code, _out, err = synth_runs.capture_main(ablation.main, [root, "--times", "60"])
            self.assertEqual(code, 2)
            self.assertIn("mi_mi x dependent", err)


if __name__ == "__main__":
    unittest.main()
