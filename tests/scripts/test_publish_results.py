"""scripts/publish_results.sh: reference results only from one clean runner revision."""

import json
import os
import shutil
import subprocess
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
PUBLISH = os.path.join(ROOT, "scripts", "publish_results.sh")


class PublishResultsTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp()
        self.sweep = os.path.join(self.tmp, "sweep")
        self.results = os.path.join(self.tmp, "results")
        # One part of a comparison sweep with statistics (no figures are made for it).
        os.makedirs(os.path.join(self.sweep, "replica_office0", "compare"))
        with open(os.path.join(self.sweep, "replica_office0", "compare", "comparison.md"),
                  "w") as f:
            f.write("# statistics\n")

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def run_(self, git_revisions, *args):
        for seed, rev in enumerate(git_revisions, start=1):
            d = os.path.join(self.sweep, "replica_office0", "mi", f"seed_{seed:03d}")
            os.makedirs(d, exist_ok=True)
            with open(os.path.join(d, "summary.json"), "w") as f:
                json.dump({"git": rev, "complete": True, "strategy": "mi", "seed": seed}, f)
        return subprocess.run(["bash", PUBLISH, *args, self.sweep, self.results],
                              capture_output=True, text=True)

    def published(self, seed):
        return os.path.exists(os.path.join(self.results, "comparison", "replica_office0", "runs",
                                           "mi", f"seed_{seed:03d}", "summary.json"))

    def test_runs_of_one_clean_revision_are_published(self):
        r = self.run_(["15d8cee6d3", "15d8cee6d3"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(self.published(1) and self.published(2))

    def test_a_run_from_a_dirty_tree_stops_everything(self):
        r = self.run_(["15d8cee6d3", "bc1569f479-dirty"])
        self.assertEqual(r.returncode, 2)
        self.assertIn("bc1569f479-dirty: 1 runs, e.g. replica_office0/mi/seed_002", r.stderr)
        self.assertIn("--any-revision", r.stderr)
        self.assertFalse(self.published(1))

    def test_runs_of_two_revisions_stop_everything(self):
        r = self.run_(["15d8cee6d3", "a3699d1f72"])
        self.assertEqual(r.returncode, 2)
        self.assertIn("more than one runner revision", r.stderr)
        self.assertFalse(os.path.exists(self.results))

    def test_any_revision_publishes_all_the_same(self):
        r = self.run_(["15d8cee6d3", "bc1569f479-dirty"], "--any-revision")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(self.published(2))


if __name__ == "__main__":
    unittest.main()
