"""Unit tests of scripts/mmx_runs.py: file readers, PLY parser, run list, skip rule."""

import json
import os
import struct
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402

import mmx_runs  # noqa: E402
import synth_runs  # noqa: E402
from mmx_runs import InputError  # noqa: E402


class TempDirTest(unittest.TestCase):
    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory()
        self.tmp = self._tmp.name

    def tearDown(self):
        self._tmp.cleanup()

    def write(self, rel, text):
        path = os.path.join(self.tmp, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w") as f:
            f.write(text)
        return path


class ReadCsvTest(TempDirTest):
    def test_reads_columns_empty_cells_as_nan_and_keeps_extra_columns(self):
        p = self.write("a.csv", "t,x,extra\n0.2,1.5,\n0.4,nan,3\n")
        table = mmx_runs.read_csv(p, ("t", "x"))
        np.testing.assert_array_equal(table["t"], [0.2, 0.4])
        self.assertEqual(table["x"][0], 1.5)
        self.assertTrue(np.isnan(table["x"][1]))
        self.assertTrue(np.isnan(table["extra"][0]))
        self.assertEqual(table["extra"][1], 3.0)

    def test_missing_column_names_file_and_column(self):
        p = self.write("a.csv", "t,x\n0.2,1\n")
        with self.assertRaises(InputError) as cm:
            mmx_runs.read_csv(p, ("t", "spatial_gain"))
        self.assertEqual(cm.exception.code, 3)
        self.assertIn(p + ":1", str(cm.exception))
        self.assertIn("spatial_gain", str(cm.exception))

    def test_bad_number_names_line_and_column(self):
        p = self.write("a.csv", "t,x\n0.2,1\n0.4,abc\n")
        with self.assertRaises(InputError) as cm:
            mmx_runs.read_csv(p, ("t",))
        self.assertIn(p + ":3", str(cm.exception))
        self.assertIn("'x'", str(cm.exception))

    def test_ragged_row_and_empty_file(self):
        p = self.write("a.csv", "t,x\n0.2\n")
        with self.assertRaisesRegex(InputError, r"a.csv:2: 1 fields, header has 2"):
            mmx_runs.read_csv(p)
        p = self.write("b.csv", "")
        with self.assertRaisesRegex(InputError, "empty file"):
            mmx_runs.read_csv(p)

    def test_time_must_increase(self):
        p = self.write("e.csv", "t,x\n0.2,1\n0.2,2\n")
        table = mmx_runs.read_csv(p)
        with self.assertRaisesRegex(InputError, "e.csv:3: column 't' is not strictly increasing"):
            mmx_runs.check_time_column(p, table)


class SummaryTest(TempDirTest):
    def test_synthetic_run_reads_back(self):
        d = os.path.join(self.tmp, "run")
        rows = synth_runs.write_run(d, "mi_mi", 4, duration=2.0, with_map=False)
        s = mmx_runs.read_summary(d)
        self.assertEqual((s["strategy"], s["seed"], s["complete"]), ("mi_mi", 4, True))
        e = mmx_runs.read_entropy(d)
        self.assertEqual(e["t"].size, len(rows))
        self.assertAlmostEqual(e["spatial_gain"][-1], rows[-1][4], places=5)
        sources = mmx_runs.summary_sources(s)
        self.assertEqual(len(sources), 3)
        self.assertEqual(sources[0][2], (1.2, 0.5, 0.9))

    def test_bad_strategy_and_bad_json(self):
        self.write("r/summary.json", json.dumps({"strategy": "random", "seed": 1,
                                                 "complete": True}))
        with self.assertRaisesRegex(InputError, "strategy"):
            mmx_runs.read_summary(os.path.join(self.tmp, "r"))
        self.write("q/summary.json", "{not json")
        with self.assertRaisesRegex(InputError, "q/summary.json: not valid JSON"):
            mmx_runs.read_summary(os.path.join(self.tmp, "q"))


class RunStatusTest(TempDirTest):
    def test_complete_incomplete_absent(self):
        d = lambda n: os.path.join(self.tmp, n)  # noqa: E731
        self.write("done/summary.json", '{"complete": true}')
        self.write("partial/summary.json", '{"complete": false}')
        self.write("broken/summary.json", '{"complete": tru')
        self.write("nosummary/entropy.csv", "t\n")
        self.write("stringtrue/summary.json", '{"complete": "true"}')
        self.assertEqual(mmx_runs.run_status(d("done")), "complete")
        self.assertEqual(mmx_runs.run_status(d("partial")), "incomplete")
        self.assertEqual(mmx_runs.run_status(d("broken")), "incomplete")
        self.assertEqual(mmx_runs.run_status(d("nosummary")), "incomplete")
        self.assertEqual(mmx_runs.run_status(d("stringtrue")), "incomplete")
        self.assertEqual(mmx_runs.run_status(d("missing")), "absent")


class RunListTest(unittest.TestCase):
    def test_names_and_arguments(self):
        runs = mmx_runs.make_run_list(["mi", "cmi_mi"], [1, 2], duration="20",
                                      config="/c.yaml", sets=["a.b=3"])
        self.assertEqual([n for n, _ in runs],
                         ["mi/seed_001", "mi/seed_002", "cmi_mi/seed_001", "cmi_mi/seed_002"])
        self.assertEqual(runs[3][1], ["--strategy", "cmi_mi", "--seed", "2", "--config",
                                      "/c.yaml", "--duration", "20", "--set", "a.b=3"])

    def test_config_per_strategy(self):
        runs = mmx_runs.make_run_list(["mi", "mi_mi"], [1], config="/c/{strategy}.yaml")
        self.assertEqual([r[1][5] for r in runs], ["/c/mi.yaml", "/c/mi_mi.yaml"])

    def test_grid_is_a_product_in_the_name(self):
        grid = mmx_runs.parse_grid(["map.resolution=0.1,0.05", "x=a"])
        runs = mmx_runs.make_run_list(["mi"], [7], grid)
        self.assertEqual([n for n, _ in runs], ["mi/seed_007__map.resolution=0.1__x=a",
                                                "mi/seed_007__map.resolution=0.05__x=a"])
        self.assertEqual(runs[1][1][-4:], ["--set", "map.resolution=0.05", "--set", "x=a"])

    def test_wide_seeds_pad_to_the_largest(self):
        runs = mmx_runs.make_run_list(["mi"], [5, 1234])
        self.assertEqual([n for n, _ in runs], ["mi/seed_0005", "mi/seed_1234"])

    def test_colliding_names_and_bad_input_are_usage_errors(self):
        grid = mmx_runs.parse_grid(["scene.mesh=a/b.ply,a_b.ply"])
        with self.assertRaises(InputError) as cm:
            mmx_runs.make_run_list(["mi"], [1], grid)
        self.assertEqual(cm.exception.code, 2)
        for bad in (lambda: mmx_runs.parse_seeds("1-x"), lambda: mmx_runs.parse_seeds("5-2"),
                    lambda: mmx_runs.parse_strategies("mi,greedy"),
                    lambda: mmx_runs.parse_grid(["novalues"]),
                    lambda: mmx_runs.parse_grid(["a=1,"]),
                    lambda: mmx_runs.make_run_list(["mi"], [1], [("a", ["1"])], ["a=2"])):
            with self.assertRaises(InputError) as cm:
                bad()
            self.assertEqual(cm.exception.code, 2)

    def test_seeds_and_index_lists(self):
        self.assertEqual(mmx_runs.parse_seeds("0-3,9,2"), [0, 1, 2, 3, 9])
        self.assertEqual(mmx_runs.compress_indices([1, 2, 3, 5, 7, 8]), "1-3,5,7-8")
        self.assertEqual(mmx_runs.compress_indices([4]), "4")

    def test_run_list_round_trip(self):
        with tempfile.TemporaryDirectory() as tmp:
            runs = mmx_runs.make_run_list(["mi_mi"], [1, 2], sets=["k=v with space"])
            mmx_runs.write_run_list(tmp, runs)
            self.assertEqual(mmx_runs.read_run_list(tmp), runs)


class PlyTest(TempDirTest):
    def test_binary_and_ascii_meshes_read_the_same(self):
        for binary in (True, False):
            p = os.path.join(self.tmp, f"m{binary}.ply")
            verts, faces = synth_runs.write_mesh_ply(p, binary=binary)
            ply = mmx_runs.read_ply(p)
            v = ply["vertex"]
            np.testing.assert_allclose(np.column_stack([v["x"], v["y"], v["z"]]),
                                       [vv[:3] for vv in verts])
            np.testing.assert_array_equal(v["red"], [vv[3] for vv in verts])
            np.testing.assert_array_equal(ply["face"]["vertex_indices"], faces)

    def test_map_ply_as_the_runner_writes_it(self):
        p = os.path.join(self.tmp, "map.ply")
        synth_runs.write_map_ply(p, seed=3)
        v = mmx_runs.read_ply(p)["vertex"]
        n = len(synth_runs.box_points(0.2))
        self.assertEqual(v["p_occ"].size, n)
        self.assertEqual(v["p_occ"].dtype, np.float32)
        self.assertTrue(np.all(v["thermal_mean"] == np.float32(21.0)))

    def test_big_endian_and_mixed_polygons(self):
        p = os.path.join(self.tmp, "be.ply")
        with open(p, "wb") as f:
            f.write(b"ply\nformat binary_big_endian 1.0\nelement vertex 4\nproperty double x\n"
                    b"property double y\nproperty double z\nelement face 2\n"
                    b"property list uchar uint vertex_indices\nend_header\n")
            for i in range(4):
                f.write(struct.pack(">ddd", i, 2 * i, -i))
            f.write(struct.pack(">BIII", 3, 0, 1, 2))
            f.write(struct.pack(">BIIII", 4, 0, 1, 2, 3))
        ply = mmx_runs.read_ply(p)
        np.testing.assert_array_equal(ply["vertex"]["y"], [0, 2, 4, 6])
        quads = ply["face"]["vertex_indices"]
        self.assertEqual([list(q) for q in quads], [[0, 1, 2], [0, 1, 2, 3]])

    def test_truncated_and_not_ply(self):
        p = os.path.join(self.tmp, "t.ply")
        synth_runs.write_map_ply(p)
        with open(p, "rb") as f:
            data = f.read()
        with open(p, "wb") as f:
            f.write(data[:-10])
        with self.assertRaisesRegex(InputError, "t.ply: binary body too short"):
            mmx_runs.read_ply(p)
        q = self.write("x.ply", "solid ascii stl\n")
        with self.assertRaisesRegex(InputError, "x.ply: not a PLY file"):
            mmx_runs.read_ply(q)


if __name__ == "__main__":
    unittest.main()
