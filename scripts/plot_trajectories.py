#!/usr/bin/python3
"""The paper's Fig. 4: the scene from above and from the side, each strategy's trajectories
drawn over it (MI blue, MI+MI black, CMI+MI red), people / heat sources marked.

    /usr/bin/python3 scripts/plot_trajectories.py SWEEP_DIR|RUN_DIR [--out DIR]
        [--mesh FILE.ply] [--background auto|mesh|map] [--color height|temperature]
        [--occupied P] [--clip FRACTION] [--include-incomplete]

Writes fig4_trajectories.png and .pdf into DIR (default: SWEEP_DIR/plots, or RUN_DIR itself
for one run). Columns: the scene with the sources named (Fig. 4a); one per strategy (its
lowest-seed run's occupied map cells overlaid in its colour, as in Fig. 4b-d, and all its
runs' trajectories, a dot at each start); an overlay of every strategy's trajectories when
there is more than one (Fig. 4e). Rows: top view (x-y) and side view (x-z). The runs of a
--grid sweep (folder names seed_NNN__key=value) get one figure per variant, in DIR/<variant>/.

The scene: the mesh named by --mesh, else the run's summary.json scene.mesh when it is a
readable PLY (ascii or binary; a relative path is tried from the current folder, the
repository root, its configs/ folder and the run folder), else the occupied cells
(p_occ or occupancy >= --occupied) of the first run's map.ply. The top --clip fraction of
the scene's height (its ceiling) is left out of the top view, and the nearest --clip
fraction of its depth (the near wall) out of the side view.

Exit codes: 0 written, 1 cannot write, 2 usage / no finished run, 3 a malformed or
unreadable file (named in the message).
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mmx_runs  # noqa: E402
from mmx_runs import COLORS, LABELS, STRATEGIES, InputError  # noqa: E402

import numpy as np  # noqa: E402

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# (horizontal axis, vertical axis, depth axis, depth sign): depth*sign grows towards the viewer.
VIEWS = {"top": (0, 1, 2, +1), "side": (0, 2, 1, -1)}
AXIS_NAMES = "xyz"


class Scene:
    """Scene geometry for drawing: triangles (mesh) or points (map cells), with a scalar."""

    def __init__(self, source, vertices, faces=None, temperature=None):
        self.source = source
        self.vertices = vertices            # (n, 3) float
        self.faces = faces                  # (m, 3) int or None
        self.temperature = temperature      # (n,) float or None

    @property
    def bounds(self):
        return self.vertices.min(axis=0), self.vertices.max(axis=0)


def load_mesh(path):
    """A PLY mesh (or point cloud) as a Scene; the red channel is kept as temperature."""
    ply = mmx_runs.read_ply(path)
    v = ply.get("vertex")
    if not v or not all(k in v for k in "xyz"):
        raise InputError(f"{path}: no vertex element with x, y, z")
    vertices = np.column_stack([v["x"], v["y"], v["z"]]).astype(float)
    if vertices.shape[0] == 0:
        raise InputError(f"{path}: no vertices")
    faces = None
    face = ply.get("face")
    if face:
        key = "vertex_indices" if "vertex_indices" in face else next(iter(face), None)
        f = face.get(key) if key else None
        if isinstance(f, np.ndarray) and f.ndim == 2 and f.shape[1] >= 3 and f.shape[0]:
            faces = f[:, :3].astype(np.int64)
        elif isinstance(f, list) and f:
            # Polygons: fan-triangulate.
            tris = [(p[0], p[i], p[i + 1]) for p in f for i in range(1, len(p) - 1)]
            faces = np.array(tris, dtype=np.int64).reshape(-1, 3)
        if faces is not None and (faces.min() < 0 or faces.max() >= vertices.shape[0]):
            raise InputError(f"{path}: face vertex index out of range")
    temperature = v["red"].astype(float) if "red" in v else None
    return Scene(path, vertices, faces, temperature)


# map.ply property names: the occupancy probability and the thermal mean, each under
# either of the names the runner has used.
OCCUPANCY_NAMES = ("p_occ", "occupancy")
THERMAL_MEAN_NAMES = ("thermal_mean", "temperature")


def load_map_points(path, occupied):
    """The occupied cells of a run's map.ply as a Scene (the thermal mean as temperature)."""
    ply = mmx_runs.read_ply(path)
    v = ply.get("vertex")
    occ = next((k for k in OCCUPANCY_NAMES if v and k in v), None)
    if not v or not all(k in v for k in "xyz") or occ is None:
        raise InputError(f"{path}: the vertex element needs x, y, z and one of "
                         f"{', '.join(OCCUPANCY_NAMES)}")
    keep = v[occ] >= occupied
    if not keep.any():
        raise InputError(f"{path}: no cell with {occ} >= {occupied}")
    pts = np.column_stack([v["x"][keep], v["y"][keep], v["z"][keep]]).astype(float)
    mean = next((k for k in THERMAL_MEAN_NAMES if k in v), None)
    temp = v[mean][keep].astype(float) if mean else None
    return Scene(path, pts, None, temp)


def resolve_mesh_path(mesh, run_dir):
    """summary.json's scene.mesh as a readable PLY path, or None."""
    if not isinstance(mesh, str) or not mesh.lower().endswith(".ply"):
        return None
    for cand in ([mesh] if os.path.isabs(mesh) else
                 [os.path.join(os.getcwd(), mesh), os.path.join(REPO, mesh),
                  os.path.join(REPO, "configs", mesh), os.path.join(run_dir, mesh)]):
        if os.path.isfile(cand) and os.access(cand, os.R_OK):
            return cand
    return None


def load_runs(root, include_incomplete):
    dirs = mmx_runs.find_run_dirs(root)
    runs, skipped = [], []
    for d in dirs:
        if not os.path.exists(os.path.join(d, "summary.json")):
            skipped.append((d, "no summary.json"))
            continue
        summary = mmx_runs.read_summary(d)
        if not summary["complete"] and not include_incomplete:
            skipped.append((d, "\"complete\": false"))
            continue
        traj = mmx_runs.read_trajectory(d)
        runs.append((d, summary, traj))
    for d, why in skipped:
        print(f"note: skipping {d}: {why}", file=sys.stderr)
    if not runs:
        if not dirs:
            raise InputError(f"{root}: no run folders below it", mmx_runs.EXIT_USAGE)
        raise InputError(f"{root}: no finished runs among {len(dirs)} run folder(s)",
                         mmx_runs.EXIT_USAGE)
    runs.sort(key=lambda r: (STRATEGIES.index(r[1]["strategy"]), r[1]["seed"], r[0]))
    return runs


def _view_geometry(scene, view, clip):
    """Projected 2-D geometry of the scene for one view, far to near, with a shade in [0,1]."""
    h, v, d, sign = VIEWS[view]
    lo, hi = scene.bounds
    depth = scene.vertices[:, d] * sign
    dlo, dhi = (lo[d], hi[d]) if sign > 0 else (-hi[d], -lo[d])
    cut = dhi - clip * (dhi - dlo)
    span = max(cut - dlo, 1e-9)
    if scene.faces is not None:
        fd = depth[scene.faces]                    # (m, 3)
        keep = fd.max(axis=1) <= cut
        faces = scene.faces[keep]
        order = np.argsort(fd[keep].mean(axis=1), kind="stable")
        faces = faces[order]
        polys = scene.vertices[faces][:, :, [h, v]]
        shade = (depth[faces].mean(axis=1) - dlo) / span
        value = None if scene.temperature is None else scene.temperature[faces].mean(axis=1)
        return "mesh", polys, np.clip(shade, 0, 1), value
    keep = np.flatnonzero(depth <= cut)
    # Only the nearest point of each projected cell is visible: keep that one alone, so
    # that a translucent overlay is one layer deep.
    q = np.round(scene.vertices[keep][:, [h, v]] / max(cell_size(scene.vertices), 1e-6))
    order = np.lexsort((-depth[keep], q[:, 1], q[:, 0]))
    qs = q[order]
    first = np.ones(len(order), dtype=bool)
    first[1:] = np.any(qs[1:] != qs[:-1], axis=1)
    keep = keep[order[first]]
    keep = keep[np.argsort(depth[keep], kind="stable")]
    pts = scene.vertices[keep][:, [h, v]]
    shade = (depth[keep] - dlo) / span
    value = None if scene.temperature is None else scene.temperature[keep]
    return "points", pts, np.clip(shade, 0, 1), value


def cell_size(points):
    """The map resolution: the most common spacing between distinct x coordinates."""
    xs = np.unique(np.round(points[:, 0], 5))
    if xs.size < 2:
        return 0.1
    d = np.diff(xs)
    return float(np.percentile(d, 10))


def _draw_scene(ax, geom, color_mode, cmap, norm, point_size=1.5):
    from matplotlib.collections import PolyCollection

    kind, data, shade, value = geom
    g = 0.55 + 0.37 * shade
    colors = np.column_stack([g, g, g, np.ones_like(g)])
    if color_mode == "temperature" and value is not None:
        known = np.isfinite(value)          # cells without an estimate stay grey
        colors[known] = cmap(norm(value[known]))
        colors[known, :3] *= (0.65 + 0.35 * shade[known])[:, None]
    if kind == "mesh":
        pc = PolyCollection(data, facecolors=colors, edgecolors="none", antialiaseds=False,
                            rasterized=True, zorder=1)
        ax.add_collection(pc)
    else:
        ax.scatter(data[:, 0], data[:, 1], s=point_size, c=colors, marker="s", linewidths=0,
                   rasterized=True, zorder=1)


def plot(runs, scene, out_dir, color_mode="height", clip=0.1, occupied=0.5, log=None):
    log = log or sys.stderr
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import Normalize

    plt.rcParams.update({"font.size": 8, "axes.titlesize": 9, "savefig.dpi": 200,
                         "pdf.fonttype": 42})
    strategies = [s for s in STRATEGIES if any(r[1]["strategy"] == s for r in runs)]
    columns = ["scene"] + strategies + (["all"] if len(strategies) > 1 else [])
    lo, hi = scene.bounds
    # Every run's trajectory widens the drawn area if it leaves the scene's bounds.
    for _d, _s, traj in runs:
        p = np.column_stack([traj["x"], traj["y"], traj["z"]])
        lo, hi = np.minimum(lo, p.min(axis=0)), np.maximum(hi, p.max(axis=0))
    pad = 0.05 * (hi - lo).max()
    cmap = plt.get_cmap("inferno")
    norm = None
    if color_mode == "temperature":
        if scene.temperature is None:
            print(f"note: {scene.source} has no temperature; colouring by height", file=log)
            color_mode = "height"
        else:
            t = scene.temperature[np.isfinite(scene.temperature)]
            norm = Normalize(float(np.percentile(t, 1)), float(np.percentile(t, 99.5)))

    # Each strategy's own map (its lowest-seed run's map.ply) for the overlay of Fig. 4b-d.
    overlays = {}
    for s in strategies:
        first = next(r for r in runs if r[1]["strategy"] == s)
        path = os.path.join(first[0], "map.ply")
        if os.path.exists(path):
            overlays[s] = load_map_points(path, occupied)

    width_ratios = [(hi[0] - lo[0])] * len(columns)
    heights = [(hi[1] - lo[1]), (hi[2] - lo[2])]
    col_w = 2.6
    fig_h = col_w * (heights[0] + heights[1]) / width_ratios[0] + 0.9
    fig, axes = plt.subplots(2, len(columns), figsize=(col_w * len(columns), fig_h),
                             squeeze=False, gridspec_kw={"height_ratios": heights},
                             constrained_layout=True)
    geoms = {view: _view_geometry(scene, view, clip) for view in VIEWS}
    # Map cells drawn as squares about one cell wide (72 points an inch, axes ~85% of a column).
    points_per_m = 72.0 * col_w * 0.85 / float((hi[0] - lo[0]) + 2 * pad)
    def cell_marker(points):
        return max(0.3, (cell_size(points) * points_per_m) ** 2)
    scene_marker = cell_marker(scene.vertices) if scene.faces is None else 1.0
    sources = mmx_runs.summary_sources(runs[0][1], os.path.join(runs[0][0], "summary.json"))
    letters = "abcdefgh"
    for row, view in enumerate(VIEWS):
        h, v, _d, _sign = VIEWS[view]
        for col, column in enumerate(columns):
            ax = axes[row][col]
            _draw_scene(ax, geoms[view], color_mode, cmap, norm, scene_marker)
            if column in overlays:
                og = _view_geometry(overlays[column], view, clip)
                ax.scatter(og[1][:, 0], og[1][:, 1], s=cell_marker(overlays[column].vertices),
                           color=COLORS[column], alpha=0.3,
                           marker="s", linewidths=0, rasterized=True, zorder=2)
            # In the overlay, runs interleave by seed so that no strategy hides the others.
            ordered = (sorted(runs, key=lambda r: (r[1]["seed"],
                                                   STRATEGIES.index(r[1]["strategy"])))
                       if column == "all" else runs)
            for d, summary, traj in ordered:
                s = summary["strategy"]
                if column not in ("all", s):
                    continue  # the scene column has no trajectories
                p = np.column_stack([traj["x"], traj["y"], traj["z"]])
                ax.plot(p[:, h], p[:, v], color=COLORS[s], linewidth=0.9, alpha=0.85,
                        zorder=3, solid_capstyle="round")
                ax.plot(p[0, h], p[0, v], marker="o", markersize=3, color=COLORS[s],
                        zorder=4)
            for name, _kind, pos, _found in sources:
                ax.plot(pos[h], pos[v], marker="*", markersize=9, markerfacecolor="#ffcc00",
                        markeredgecolor="black", markeredgewidth=0.6, zorder=5)
                if col == 0 and row == 0:
                    ax.annotate(name, (pos[h], pos[v]), xytext=(4, 3),
                                textcoords="offset points", fontsize=6, zorder=6,
                                bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none",
                                          alpha=0.7))
            ax.set_xlim(lo[h] - pad, hi[h] + pad)
            ax.set_ylim(lo[v] - pad, hi[v] + pad)
            ax.set_aspect("equal")
            ax.set_xlabel(f"{AXIS_NAMES[h]} (m)")
            if col == 0:
                ax.set_ylabel(f"{AXIS_NAMES[v]} (m)")
            if row == 0:
                n = sum(1 for r in runs if column in ("all", r[1]["strategy"]))
                if column == "scene":
                    ax.set_title(f"({letters[col]}) Scene")
                else:
                    label = "All strategies" if column == "all" else LABELS[column]
                    ax.set_title(f"({letters[col]}) {label}, {n} run{'s' if n != 1 else ''}")
            ax.tick_params(length=2)
    fig.suptitle(f"Top view (x-y) and side view (x-z); scene: {os.path.basename(scene.source)}",
                 fontsize=8, color="0.3")
    os.makedirs(out_dir, exist_ok=True)
    written = []
    for ext in ("png", "pdf"):
        path = os.path.join(out_dir, f"fig4_trajectories.{ext}")
        # No creation date in the PDF (as plot_entropy.py): the same runs give the same bytes.
        fig.savefig(path, metadata={"CreationDate": None} if ext == "pdf" else None)
        written.append(path)
    plt.close(fig)
    return written


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("path", help="a sweep folder or one run folder")
    p.add_argument("--out", help="where to write (default: SWEEP_DIR/plots or RUN_DIR)")
    p.add_argument("--mesh", help="the scene mesh (PLY) to draw instead of summary.json's")
    p.add_argument("--background", choices=("auto", "mesh", "map"), default="auto",
                   help="auto: the mesh if readable, else the first run's map.ply")
    p.add_argument("--color", choices=("height", "temperature"), default="height",
                   help="scene colour: grey by height/depth, or the temperature (red channel)")
    p.add_argument("--occupied", type=float, default=0.5,
                   help="map.ply cells with p_occ (occupancy) >= this are drawn (default 0.5)")
    p.add_argument("--clip", type=float, default=0.1,
                   help="fraction of the scene cut off towards the viewer (ceiling, near "
                        "wall; default 0.1)")
    p.add_argument("--include-incomplete", action="store_true")
    a = p.parse_args(argv)
    if not 0 <= a.clip < 1:
        print("error: --clip must be in [0, 1)", file=sys.stderr)
        return 2
    try:
        runs = load_runs(a.path, a.include_incomplete)
        scene = None
        if a.background in ("auto", "mesh"):
            mesh = a.mesh
            if mesh is None:
                mesh = resolve_mesh_path(runs[0][1].get("scene", {}).get("mesh"), runs[0][0])
            elif not os.path.isfile(mesh):
                raise InputError(f"--mesh {mesh}: no such file")
            if mesh is not None:
                scene = load_mesh(mesh)
            elif a.background == "mesh":
                raise InputError("--background mesh: summary.json's scene.mesh is not a "
                                 "readable PLY; pass --mesh FILE", mmx_runs.EXIT_USAGE)
        if scene is None:
            map_path = next((os.path.join(d, "map.ply") for d, _s, _t in runs
                             if os.path.exists(os.path.join(d, "map.ply"))), None)
            if map_path is None:
                raise InputError("no scene to draw: no readable mesh and no map.ply in any run",
                                 mmx_runs.EXIT_USAGE)
            print(f"note: drawing the scene from {map_path}", file=sys.stderr)
            scene = load_map_points(map_path, a.occupied)
        single = len(mmx_runs.find_run_dirs(a.path)) == 1 and os.path.exists(
            os.path.join(a.path, "summary.json"))
        out = a.out or (a.path if single else os.path.join(a.path, "plots"))
        # Runs of a --grid sweep: one figure per grid variant, as plot_entropy.py does.
        variants = {}
        for r in runs:
            variants.setdefault(mmx_runs.variant_of(r[0], a.path), []).append(r)
        written = []
        for variant, group in sorted(variants.items()):
            out_dir = os.path.join(out, variant) if variant else out
            written += plot(group, scene, out_dir, a.color, a.clip, a.occupied)
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return e.code
    except OSError as e:
        print(f"error: cannot write the figure: {e}", file=sys.stderr)
        return 1
    print(f"wrote {', '.join(written)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
