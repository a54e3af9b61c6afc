"""scripts/report.py: the page holds the tables and figures, failed runs come first, and
headless Chromium renders it (DOM with the tables, a screenshot that is not blank)."""

import html.parser
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402

import report  # noqa: E402
import synth_runs  # noqa: E402


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


class Tables(html.parser.HTMLParser):
    """Rows of each table by id: {id: [[cell text]]}, and the <img> count."""

    def __init__(self):
        super().__init__()
        self.tables, self.images, self._table, self._row, self._cell = {}, 0, None, None, None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "table":
            self._table = a.get("id")
            self.tables[self._table] = []
        elif tag == "tr" and self._table:
            self._row = []
        elif tag in ("td", "th") and self._row is not None:
            self._cell = ""
        elif tag == "img" and a.get("src", "").startswith("data:image/png;base64,"):
            self.images += 1

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self._row.append(self._cell.strip())
            self._cell = None
        elif tag == "tr" and self._row is not None:
            self.tables[self._table].append(self._row)
            self._row = None
        elif tag == "table":
            self._table = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data


class ReportTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="mmx_report_")
        cls.sweep = os.path.join(cls.tmp, "sweep")
        synth_runs.write_sweep(cls.sweep, seeds=(1, 2, 3), duration=60.0)
        # One unfinished run, and keys another engineer's planner adds to summary.json.
        synth_runs.write_run(os.path.join(cls.sweep, "mi_mi", "seed_004"), "mi_mi", 4,
                             duration=30.0, complete=False)
        path = os.path.join(cls.sweep, "cmi_mi", "seed_002", "summary.json")
        with open(path) as f:
            s = json.load(f)
        s.update(recoveries=3, min_clearance=0.21, crashed=True, crash="contact at t = 12 s")
        with open(path, "w") as f:
            json.dump(s, f)
        # plans.csv with the `mode` column the new planner writes, in one run.
        with open(os.path.join(cls.sweep, "mi", "seed_001", "plans.csv"), "w") as f:
            f.write("t,mode,candidates\n0.0,local,10\n1.0,local,9\n2.0,recovery,4\n")
        cls.out = os.path.join(cls.tmp, "report")
        p = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "report.py"),
                            cls.sweep, "--out", cls.out], stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True, timeout=300)
        cls.proc = p
        cls.index = os.path.join(cls.out, "index.html")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_page_has_the_tables_figures_and_failed_runs_first(self):
        self.assertEqual(self.proc.returncode, 0, self.proc.stderr)
        self.assertIn("report: [6/6]", self.proc.stderr)  # progress
        with open(self.index, encoding="utf-8") as f:
            page = f.read()
        self.assertNotRegex(page, r"(src|href)=['\"]https?:")  # self-contained
        t = Tables()
        t.feed(page)
        self.assertIn("stats", t.tables)
        self.assertIn("runs", t.tables)
        runs = t.tables["runs"]
        header, rows = runs[0], runs[1:]
        self.assertEqual(len(rows), 10)
        self.assertIn("recoveries", header)
        self.assertIn("min_clearance", header)
        # The incomplete and the crashed run first.
        self.assertEqual({rows[0][0], rows[1][0]}, {"cmi_mi/seed_002", "mi_mi/seed_004"})
        crashed = next(r for r in rows if r[0] == "cmi_mi/seed_002")
        self.assertEqual(crashed[header.index("recoveries")], "3")
        self.assertEqual(crashed[header.index("crashed")], "yes")
        self.assertTrue(all(r[header.index("complete")] == "yes" for r in rows[2:]))
        mi1 = next(r for r in rows if r[0] == "mi/seed_001")
        self.assertEqual(mi1[header.index("plans by mode")], "local 2recovery 1")
        # Stats: one row per metric, one column per strategy; the median of 3 runs.
        stats = t.tables["stats"]
        self.assertEqual(stats[0][1:], ["MI", "MI+MI", "CMI+MI"])
        self.assertEqual(len(stats) - 1, len(report.METRICS))
        gains = sorted(synth_runs.entropy_rows("mi", s, 60.0)[0][-1][4] for s in (1, 2, 3))
        self.assertTrue(stats[1][1].startswith(f"{gains[1]:,.0f}"), stats[1])
        # Five curves with bands and the trajectory figure, all embedded.
        self.assertEqual(t.images, 6)

    def test_grid_variants_get_their_own_curves_and_statistics(self):
        grid = os.path.join(self.tmp, "grid")
        for v in ("map.resolution=0.1", "map.resolution=0.2"):
            for strategy in ("mi", "cmi_mi"):
                for seed in (1, 2):
                    synth_runs.write_run(os.path.join(grid, strategy, f"seed_{seed:03d}__{v}"),
                                         strategy, seed, duration=30.0)
        out = os.path.join(self.tmp, "grid_report")
        self.assertEqual(report.main([grid, "--out", out, "--no-trajectories"]), 0)
        with open(os.path.join(out, "index.html"), encoding="utf-8") as f:
            page = f.read()
        t = Tables()
        t.feed(page)
        self.assertEqual(t.images, 10)  # five curves per variant
        self.assertIn("[map.resolution=0.2]", page)
        self.assertEqual(sorted(k for k in t.tables if k.startswith("stats")),
                         ["stats-0", "stats-1"])
        self.assertEqual(len(t.tables["runs"]) - 1, 8)

    def test_headless_chromium_renders_the_tables(self):
        browser = chromium()
        self.assertIsNotNone(browser, "chromium is not installed (scripts/setup.sh installs it)")
        profile = os.path.join(self.tmp, "profile")
        common = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                  f"--user-data-dir={profile}", "--window-size=1280,1600"]
        url = "file://" + os.path.abspath(self.index)
        dom = subprocess.run(common + ["--dump-dom", url], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, timeout=120)
        self.assertEqual(dom.returncode, 0, dom.stderr[-2000:])
        t = Tables()
        t.feed(dom.stdout)
        self.assertEqual(len(t.tables.get("runs", [])), 11)
        self.assertEqual(len(t.tables.get("stats", [])), len(report.METRICS) + 1)
        shot = os.path.join(self.tmp, "shot.png")
        p = subprocess.run(common + [f"--screenshot={shot}", url], stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True, timeout=120)
        self.assertEqual(p.returncode, 0, p.stderr[-2000:])
        import matplotlib.image

        img = matplotlib.image.imread(shot)
        self.assertEqual(img.shape[:2], (1600, 1280))
        grey = img[..., :3].mean(axis=2)
        self.assertGreater(grey.std(), 0.05)  # not blank
        # The header bar is dark, the page below it light, and the plots add colour.
        self.assertLess(grey[:40].mean(), 0.35)
        self.assertGreater(grey[200:].mean(), 0.6)
        rgb = img[..., :3]
        self.assertGreater(np.mean(np.ptp(rgb, axis=2) > 0.3), 0.001)


if __name__ == "__main__":
    unittest.main()
