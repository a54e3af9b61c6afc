"""scripts/plot_trajectories.py: scene sources, projection, figure, documented errors."""

import json
import os
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402

import plot_trajectories  # noqa: E402
import synth_runs  # noqa: E402


def run_main(*args):
    return synth_runs.capture_main(plot_trajectories.main, args)


class ProjectionTest(unittest.TestCase):
    def test_top_view_drops_the_ceiling_and_orders_far_to_near(self):
        # Floor (z=0), a table (z=1) and a ceiling (z=3) as points 1 m apart.
        pts = np.array([[x, y, z] for z in (0.0, 1.0, 3.0) for x in (0.0, 1.0)
                        for y in (0.0, 1.0)])
        scene = plot_trajectories.Scene("s", pts)
        kind, xy, shade, _ = plot_trajectories._view_geometry(scene, "top", clip=0.1)
        self.assertEqual(kind, "points")
        # Only the table is left: the ceiling is clipped, the floor hidden under the table.
        self.assertEqual(xy.shape, (4, 2))
        np.testing.assert_allclose(sorted(map(tuple, xy)), [(0, 0), (0, 1), (1, 0), (1, 1)])
        self.assertTrue(np.all(shade == shade[0]))

    def test_side_view_drops_the_near_wall(self):
        tri = np.array([[0, 0, 0], [1, 0, 0], [0, 0, 1],        # near wall at y=0
                        [0, 5, 0], [1, 5, 0], [0, 5, 1]], float)  # far wall at y=5
        scene = plot_trajectories.Scene("m", tri, faces=np.array([[0, 1, 2], [3, 4, 5]]))
        kind, polys, _shade, _ = plot_trajectories._view_geometry(scene, "side", clip=0.1)
        self.assertEqual(kind, "mesh")
        self.assertEqual(polys.shape, (1, 3, 2))   # the far wall only, in x-z
        np.testing.assert_allclose(polys[0], [[0, 0], [1, 0], [0, 1]])


class FigureTest(synth_runs.SweepCase):
    def test_sweep_with_map_background(self):
        synth_runs.write_sweep(self.sweep, seeds=(1, 2), duration=20.0)
        code, out, err = run_main(self.sweep)
        self.assertEqual(code, 0, err)
        self.assertIn("drawing the scene from", err)   # scenes/none.ply does not exist
        for ext in ("png", "pdf"):
            path = os.path.join(self.sweep, "plots", f"fig4_trajectories.{ext}")
            self.assertGreater(os.path.getsize(path), 10000)
        # The same runs give the same bytes (no creation date in the PDF): a re-published
        # figure shows in a diff only when it changed.
        with open(path, "rb") as f:
            first = f.read()
        self.assertEqual(run_main(self.sweep)[0], 0)
        with open(path, "rb") as f:
            self.assertEqual(f.read(), first)

    def test_grid_variants_get_their_own_figure(self):
        for v in ("a=1", "a=2"):
            synth_runs.write_run(os.path.join(self.sweep, "mi", f"seed_001__{v}"), "mi", 1, 5.0)
        code, _out, err = run_main(self.sweep)
        self.assertEqual(code, 0, err)
        for v in ("a=1", "a=2"):
            self.assertTrue(os.path.exists(os.path.join(self.sweep, "plots", v,
                                                        "fig4_trajectories.png")))

    def test_single_run_with_mesh_from_summary_coloured_by_temperature(self):
        run = os.path.join(self.tmp, "run")
        synth_runs.write_run(run, "cmi_mi", 1, 10.0, with_map=False)
        mesh = os.path.join(self.tmp, "scene.ply")
        synth_runs.write_mesh_ply(mesh, binary=True)
        with open(os.path.join(run, "summary.json")) as f:
            summary = json.load(f)
        summary["scene"]["mesh"] = mesh
        with open(os.path.join(run, "summary.json"), "w") as f:
            json.dump(summary, f)
        code, _out, err = run_main(run, "--color", "temperature")
        self.assertEqual(code, 0, err)
        self.assertTrue(os.path.exists(os.path.join(run, "fig4_trajectories.png")))
        scene = plot_trajectories.load_mesh(mesh)
        self.assertEqual(scene.faces.shape, (3, 3))
        np.testing.assert_array_equal(scene.temperature, [20, 20, 37, 20, 37])

    def test_map_ply_as_the_map_module_writes_it(self):
        # src/map/ply.cpp: occupancy and temperature (NaN without an estimate), ascii here.
        path = os.path.join(self.tmp, "map.ply")
        with open(path, "w") as f:
            f.write("ply\nformat ascii 1.0\ncomment mmexplore voxel map\nelement vertex 3\n"
                    "property float x\nproperty float y\nproperty float z\n"
                    "property uchar red\nproperty uchar green\nproperty uchar blue\n"
                    "property float occupancy\nproperty float temperature\n"
                    "property float thermal_variance\nend_header\n"
                    "0 0 0 1 2 3 0.9 21.5 0.2\n0.1 0 0 1 2 3 0.4 nan 1\n"
                    "0.2 0 0 1 2 3 0.7 -nan 1\n")
        scene = plot_trajectories.load_map_points(path, 0.5)
        np.testing.assert_allclose(scene.vertices[:, 0], [0.0, 0.2], atol=1e-7)
        self.assertEqual(scene.temperature[0], np.float32(21.5))
        self.assertTrue(np.isnan(scene.temperature[1]))

    def test_errors(self):
        code, _out, err = run_main(os.path.join(self.tmp, "nothing"))
        self.assertEqual(code, 2)
        run = os.path.join(self.sweep, "mi", "seed_001")
        synth_runs.write_run(run, "mi", 1, 5.0, with_map=False)
        code, _out, err = run_main(self.sweep)
        self.assertEqual(code, 2)
        self.assertIn("no scene to draw", err)
        code, _out, err = run_main(self.sweep, "--mesh", os.path.join(self.tmp, "missing.ply"))
        self.assertEqual(code, 3)
        self.assertIn("missing.ply", err)
        with open(os.path.join(run, "trajectory.csv"), "w") as f:
            f.write("t,x,y\n0,1,2\n")
        code, _out, err = run_main(self.sweep)
        self.assertEqual(code, 3)
        self.assertIn("trajectory.csv:1: missing column(s) z, yaw", err)


if __name__ == "__main__":
    unittest.main()
