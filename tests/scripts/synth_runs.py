"""Synthetic mmexplore run folders for the script tests (the output format of `mmexplore run`).

Curves are smooth saturating functions of time with a seeded random rate per run, so that
plots look like a sweep and the tests know the exact values written.
"""

import json
import math
import os
import random
import struct
import tempfile
import unittest

ENTROPY_HEADER = ("t,frame,spatial_entropy,thermal_entropy,spatial_gain,thermal_gain,"
                  "surface_coverage,thermal_coverage,thermal_rmse,sources_found")

# Per strategy: (spatial rate, thermal rate) in 1/s — CMI+MI best thermally, MI spatially.
RATES = {"mi": (1 / 150.0, 1 / 600.0), "mi_mi": (1 / 170.0, 1 / 330.0),
         "cmi_mi": (1 / 175.0, 1 / 220.0)}
H0_SPATIAL = 120000.0
H0_THERMAL = 90000.0
SOURCES = [
    {"name": "person_1", "kind": "person", "position": [1.2, 0.5, 0.9]},
    {"name": "person_2", "kind": "person", "position": [-1.0, -2.0, 0.8]},
    {"name": "radiator", "kind": "heat_source", "position": [2.0, -1.0, 0.4]},
]


def entropy_rows(strategy, seed, duration, period=0.2, t0=0.2):
    """[(t, frame, ...)] rows as written to entropy.csv."""
    rng = random.Random(f"{strategy}/{seed}")
    ks, kt = RATES[strategy]
    ks *= rng.uniform(0.85, 1.15)
    kt *= rng.uniform(0.85, 1.15)
    found_at = sorted(rng.uniform(30, 500) for _ in SOURCES)
    rows = []
    n = int(round((duration - t0) / period)) + 1
    for i in range(n):
        t = round(t0 + i * period, 6)
        gs = 0.6 * H0_SPATIAL * (1 - math.exp(-ks * t))
        gt = 0.5 * H0_THERMAL * (1 - math.exp(-kt * t))
        cov_s = 0.85 * (1 - math.exp(-ks * t))
        cov_t = 0.7 * (1 - math.exp(-kt * t))
        rmse = "" if t < 1.0 else f"{2.0 + 3.0 * math.exp(-kt * t):.6f}"
        found = sum(1 for f in found_at if f <= t)
        rows.append((t, i, H0_SPATIAL - gs, H0_THERMAL - gt, gs, gt, cov_s, cov_t, rmse, found))
    return rows, found_at


def write_run(run_dir, strategy, seed, duration=60.0, complete=True, period=0.2, t0=0.2,
              with_map=True, extra_column=False):
    os.makedirs(run_dir, exist_ok=True)
    rows, found_at = entropy_rows(strategy, seed, duration, period, t0)
    with open(os.path.join(run_dir, "entropy.csv"), "w") as f:
        f.write(ENTROPY_HEADER + (",extra" if extra_column else "") + "\n")
        for r in rows:
            cells = [f"{r[0]:.3f}", str(r[1])] + [f"{v:.6f}" for v in r[2:8]] + [r[8], str(r[9])]
            if extra_column:
                cells.append("7")
            f.write(",".join(cells) + "\n")
    rng = random.Random(f"traj/{strategy}/{seed}")
    with open(os.path.join(run_dir, "trajectory.csv"), "w") as f:
        f.write("t,x,y,z,yaw,vx,vy,vz,yaw_rate\n")
        x, y, z, yaw = 0.0, 0.0, 1.0, 0.0
        phase = rng.uniform(0, 2 * math.pi)
        for i in range(int(duration * 10) + 1):
            t = i * 0.1
            x = 1.5 * math.sin(0.02 * t + phase) * min(1.0, t / 20.0)
            y = -0.6 + 2.0 * math.sin(0.013 * t + 2 * phase) * min(1.0, t / 20.0)
            z = 1.0 + 0.5 * math.sin(0.05 * t + phase)
            yaw = 0.1 * t
            f.write(f"{t:.1f},{x:.4f},{y:.4f},{z:.4f},{yaw:.4f},0,0,0,0.1\n")
    sources = [dict(s, first_found_t=(fa if fa <= duration else None))
               for s, fa in zip(SOURCES, found_at)]
    summary = {
        "version": "0.1.0", "git": "synthetic", "strategy": strategy, "seed": seed,
        "complete": complete, "sim_seconds": duration, "wall_seconds": duration / 4,
        "realtime_factor": 4.0, "stage_seconds": {"plan": 1.0},
        "final": {"spatial_gain": rows[-1][4]}, "sources": sources,
        "scene": {"mesh": "scenes/none.ply", "bounds_min": [-2.0, -3.2, -1.2],
                  "bounds_max": [2.4, 1.9, 1.8]},
        "config": {"seed": seed}, "extra_key": {"ignored": True},
    }
    with open(os.path.join(run_dir, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    if with_map:
        write_map_ply(os.path.join(run_dir, "map.ply"), seed)
    return rows


def box_points(step=0.1):
    """Cell centres on the walls and floor of a 4.4 x 5.1 x 3 m room plus a desk block."""
    pts = []
    xs = [round(-2.0 + step * i, 4) for i in range(int(4.4 / step) + 1)]
    ys = [round(-3.2 + step * i, 4) for i in range(int(5.1 / step) + 1)]
    zs = [round(-1.2 + step * i, 4) for i in range(int(3.0 / step) + 1)]
    for x in xs:
        for y in ys:
            pts.append((x, y, -1.2))
    for z in zs:
        for x in xs:
            pts.append((x, -3.2, z))
            pts.append((x, 1.9, z))
        for y in ys:
            pts.append((-2.0, y, z))
            pts.append((2.4, y, z))
    for x in xs:
        for y in ys:
            if 0.0 <= x <= 1.2 and -1.0 <= y <= 0.0:
                pts.append((x, y, -0.45))
    return pts


def write_map_ply(path, seed=1, step=0.2):
    """map.ply as the runner writes it: binary little endian, x,y,z,rgb,p_occ,var,mean."""
    rng = random.Random(seed)
    pts = box_points(step)
    with open(path, "wb") as f:
        f.write(("ply\nformat binary_little_endian 1.0\ncomment synthetic\n"
                 f"element vertex {len(pts)}\nproperty float x\nproperty float y\n"
                 "property float z\nproperty uchar red\nproperty uchar green\n"
                 "property uchar blue\nproperty float p_occ\nproperty float thermal_variance\n"
                 "property float thermal_mean\nend_header\n").encode("ascii"))
        for x, y, z in pts:
            p = 0.9 if rng.random() < 0.8 else 0.3
            f.write(struct.pack("<fffBBBfff", x, y, z, 128, 128, 128, p, 1.0, 21.0))


def write_mesh_ply(path, binary=True):
    """A two-triangle quad plus a triangle, with colours, ascii or binary."""
    verts = [(0, 0, 0, 20), (1, 0, 0, 20), (1, 1, 0, 37), (0, 1, 0, 20), (0.5, 0.5, 1.0, 37)]
    faces = [(0, 1, 2), (0, 2, 3), (1, 2, 4)]
    header = ("ply\nformat {} 1.0\nelement vertex 5\nproperty float x\nproperty float y\n"
              "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
              "property uchar alpha\nelement face 3\nproperty list uchar int vertex_indices\n"
              "end_header\n").format("binary_little_endian" if binary else "ascii")
    with open(path, "wb") as f:
        f.write(header.encode("ascii"))
        for x, y, z, r in verts:
            if binary:
                f.write(struct.pack("<fffBBBB", x, y, z, r, 0, 0, 255))
            else:
                f.write(f"{x} {y} {z} {r} 0 0 255\n".encode())
        for a, b, c in faces:
            if binary:
                f.write(struct.pack("<Biii", 3, a, b, c))
            else:
                f.write(f"3 {a} {b} {c}\n".encode())
    return verts, faces


def write_sweep(root, strategies=("mi", "mi_mi", "cmi_mi"), seeds=(1, 2, 3), duration=60.0,
                **kw):
    paths = []
    for s in strategies:
        for seed in seeds:
            d = os.path.join(root, s, f"seed_{seed:03d}")
            write_run(d, s, seed, duration, **kw)
            paths.append(d)
    return paths


def capture_main(main, args):
    """Runs a script's main(argv) with stdout and stderr captured: (code, out, err)."""
    import io
    from contextlib import redirect_stderr, redirect_stdout

    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = main(list(args))
    return code, out.getvalue(), err.getvalue()


class SweepCase(unittest.TestCase):
    """A test with a fresh temporary folder `tmp` and a sweep path `sweep` inside it."""

    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory()
        self.tmp = self._tmp.name
        self.sweep = os.path.join(self.tmp, "sweep")

    def tearDown(self):
        self._tmp.cleanup()
