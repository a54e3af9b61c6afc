#!/usr/bin/python3
"""One run as a video: the map growing in a top view, the vehicle, its cameras, the people found.

    /usr/bin/python3 scripts/animate_run.py RUN_DIR --out run.mp4 [--speed 20] [--fps 10]
                                           [--start S] [--end S] [--dpi 80]

Needs the run's map over time: run it with `--set run.record_map_every=1` (seconds of
simulated time between records; map_changes.bin), plus entropy.csv, trajectory.csv and
summary.json. Left, the top view: the final map faintly (where the room is), then the map's
occupied cells as they appear, each column showing its highest cell below the ceiling
coloured by its estimated temperature (grey: no estimate yet; light: floor), the path so
far (the last 30 s bold), the vehicle and the footprints of its ToF (wide, 5 m) and thermal (narrow, 2.5 m)
cameras, each person or heat source as an open circle, filled with its name and time once
found. Right, the information gained in both maps growing over time.

--speed is simulated seconds per video second (default 20: a 10 min run in 30 s), --fps the
video's frame rate. MP4 (H.264) through ffmpeg (Debian `ffmpeg`); without ffmpeg, or for
--out *.gif, an animated GIF (Pillow, larger). Progress on stderr every tenth of the frames.

Exit codes: 0 written, 1 cannot write, 2 usage / no recording in the run, 3 a malformed file.
"""

import argparse
import math
import os
import shutil
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mmx_runs  # noqa: E402
from mmx_runs import COLORS, LABELS, InputError  # noqa: E402

import numpy as np  # noqa: E402

# The cameras' horizontal fields of view (deg) and ranges (m), Table II; summary.json's
# config overrides them when it has them.
TOF = (69.0, 5.0)
THERMAL = (43.6, 2.5)
T_MIN, T_MAX = 15.0, 40.0  # colour range (degC)
TRAIL = 30.0  # s of path drawn bold; the path before it faint


class MapReplay:
    """The map over time from map_changes.bin: apply(t) brings it to the last record <= t."""

    def __init__(self, path):
        self.header, self.records = mmx_runs.read_map_changes(path)
        if not self.records:
            raise InputError(f"{path}: no records")
        nx, ny, nz = self.header["dims"]
        n = nx * ny * nz
        self.log_odds = np.zeros(n, np.float32)
        self.temperature = np.full(n, np.nan, np.float32)
        self.flags = np.zeros(n, np.uint8)
        self.next = 0
        self.t = -math.inf

    def apply(self, t):
        changed = False
        while self.next < len(self.records) and self.records[self.next][0] <= t + 1e-9:
            rt, idx, lo, temp, fl = self.records[self.next]
            self.log_odds[idx], self.temperature[idx], self.flags[idx] = lo, temp, fl
            self.t = rt
            self.next += 1
            changed = True
        return changed

    def occupied(self):
        return (self.flags & 1).astype(bool) & (self.log_odds > self.header["occupied_log_odds"])


def top_view(replay, ceiling_cut, floor_cut):
    """RGBA image (ny, nx, 4) of the occupied cells: per column the highest cell below the
    ceiling cut, coloured by temperature, grey without one, light on the floor; clear where
    nothing is known occupied."""
    import matplotlib

    nx, ny, nz = replay.header["dims"]
    res, oz = replay.header["resolution"], replay.header["origin"][2]
    occ = replay.occupied().reshape(nz, ny, nx)
    z = oz + (np.arange(nz) + 0.5) * res
    occ = occ & (z < ceiling_cut)[:, None, None]
    has = occ.any(axis=0)
    top = nz - 1 - np.argmax(occ[::-1], axis=0)  # highest occupied cell per column
    temp = replay.temperature.reshape(nz, ny, nx)
    yy, xx = np.indices((ny, nx))
    t = temp[top, yy, xx]
    cmap = matplotlib.colormaps["inferno"]
    rgba = cmap(np.clip((np.nan_to_num(t, nan=T_MIN) - T_MIN) / (T_MAX - T_MIN), 0, 1))
    rgba[np.isnan(t)] = (0.55, 0.55, 0.58, 1.0)
    floor = z[top] < floor_cut
    rgba[floor & np.isnan(t)] = (0.86, 0.86, 0.88, 1.0)
    rgba[floor & ~np.isnan(t)] = 0.55 * rgba[floor & ~np.isnan(t)] + 0.45
    rgba[~has] = (0, 0, 0, 0)
    return rgba


def interp_pose(traj, t):
    tt = traj["t"]
    x = np.interp(t, tt, traj["x"])
    y = np.interp(t, tt, traj["y"])
    yaw = np.interp(t, tt, np.unwrap(traj["yaw"]))
    return x, y, yaw


def wedge(x, y, yaw, fov_deg, rng, n=16):
    a = np.linspace(yaw - math.radians(fov_deg) / 2, yaw + math.radians(fov_deg) / 2, n)
    return np.column_stack([np.r_[x, x + rng * np.cos(a), x], np.r_[y, y + rng * np.sin(a), y]])


def camera_params(summary):
    cfg = (summary.get("config") or {}).get("sensors") or {}
    out = []
    for key, default in (("tof", TOF), ("thermal", THERMAL)):
        c = cfg.get(key) or {}
        fov = c.get("fov_x_deg", default[0])
        rng = c.get("max_range", default[1])
        out.append((float(fov), float(rng)))
    return out


def animate(run_dir, out, speed=20.0, fps=10, start=None, end=None, dpi=80, log=None):
    log = log or sys.stderr
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib import animation
    from matplotlib.patches import Polygon

    summary = mmx_runs.read_summary(run_dir)
    entropy = mmx_runs.read_entropy(run_dir)
    traj = mmx_runs.read_trajectory(run_dir)
    changes = os.path.join(run_dir, "map_changes.bin")
    if not os.path.exists(changes):
        raise InputError(f"{run_dir}: no map_changes.bin; re-run it with "
                         f"--set run.record_map_every=1 (see README, Outputs)", mmx_runs.EXIT_USAGE)
    replay = MapReplay(changes)
    strategy = summary["strategy"]
    sources = mmx_runs.summary_sources(summary, os.path.join(run_dir, "summary.json"))
    (tof_fov, tof_rng), (th_fov, th_rng) = camera_params(summary)

    t0 = entropy["t"][0] if start is None else start
    t1 = min(entropy["t"][-1], traj["t"][-1]) if end is None else end
    if not t1 > t0:
        raise InputError(f"--start/--end: empty time span {t0} .. {t1}", mmx_runs.EXIT_USAGE)
    n_frames = max(1, int(math.ceil((t1 - t0) / speed * fps)) + 1)
    times = np.minimum(t0 + np.arange(n_frames) * speed / fps, t1)

    nx, ny, nz = replay.header["dims"]
    res = replay.header["resolution"]
    ox, oy, oz = replay.header["origin"]
    extent = (ox, ox + nx * res, oy, oy + ny * res)
    bmin = (summary.get("scene") or {}).get("bounds_min") or [ox, oy, oz]
    bmax = (summary.get("scene") or {}).get("bounds_max") or [ox + nx * res, oy + ny * res,
                                                              oz + nz * res]
    ceiling_cut, floor_cut = bmax[2] - 0.25, bmin[2] + 0.15

    # The final map, faintly, so the room is there from the first frame.
    final = MapReplay(changes)
    final.apply(math.inf)
    ghost = top_view(final, ceiling_cut, floor_cut)
    ghost[..., :3] = 0.5 * ghost[..., :3] + 0.5
    ghost[..., 3] *= 0.18

    fig = plt.figure(figsize=(12.0, 5.4))
    gs = fig.add_gridspec(2, 2, width_ratios=(1.25, 1.0), hspace=0.4, wspace=0.32,
                          left=0.05, right=0.98, top=0.9, bottom=0.1)
    ax = fig.add_subplot(gs[:, 0])
    ax_s, ax_t = fig.add_subplot(gs[0, 1]), fig.add_subplot(gs[1, 1])
    ax.imshow(ghost, origin="lower", extent=extent, interpolation="nearest")
    img = ax.imshow(np.zeros((ny, nx, 4)), origin="lower", extent=extent,
                    interpolation="nearest")
    ax.set_xlim(bmin[0] - 0.3, bmax[0] + 0.3)
    ax.set_ylim(bmin[1] - 0.3, bmax[1] + 0.3)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    sm = plt.cm.ScalarMappable(cmap="inferno", norm=plt.Normalize(T_MIN, T_MAX))
    fig.colorbar(sm, ax=ax, fraction=0.035, pad=0.01, label="estimated temperature (°C)")
    color = COLORS[strategy]
    path_line, = ax.plot([], [], color="#1f77b4", linewidth=0.7, alpha=0.35)
    trail_line, = ax.plot([], [], color="#1f77b4", linewidth=1.6, alpha=0.95)
    tof_patch = Polygon(np.zeros((3, 2)), closed=True, facecolor="#4c9be8", alpha=0.18,
                        edgecolor="#4c9be8")
    th_patch = Polygon(np.zeros((3, 2)), closed=True, facecolor="#ff7f0e", alpha=0.28,
                       edgecolor="#ff7f0e")
    ax.add_patch(tof_patch)
    ax.add_patch(th_patch)
    vehicle, = ax.plot([], [], marker=(3, 0, 0), markersize=11, color="#0b3d91", linestyle="")
    person_marks, person_labels = [], []
    for name, _kind, pos, _found in sources:
        m, = ax.plot([pos[0]], [pos[1]], marker="o", markersize=10, markerfacecolor="none",
                     markeredgecolor="#2ca02c", markeredgewidth=1.8, linestyle="")
        lab = ax.annotate("", xy=(pos[0], pos[1]), xytext=(6, 6), textcoords="offset points",
                          fontsize=8, color="#1b6e1b", weight="bold")
        person_marks.append(m)
        person_labels.append(lab)
    title = ax.set_title("")

    div = 60.0 if t1 - t0 >= 120 else 1.0
    unit = "min" if div == 60.0 else "s"
    lines = []
    for a, column, label in ((ax_s, "spatial_gain", "spatial map"),
                             (ax_t, "thermal_gain", "thermal map")):
        y = entropy[column]
        a.set_xlim(t0 / div, t1 / div)
        a.set_ylim(min(0.0, np.nanmin(y)), np.nanmax(y) * 1.05 + 1e-9)
        a.set_ylabel("bits")
        a.set_title(f"Information gained, {label}", fontsize=10)
        a.grid(True, color="0.9")
        a.plot(entropy["t"] / div, y, color=color, alpha=0.12, linewidth=1)
        ln, = a.plot([], [], color=color, linewidth=2, label=LABELS[strategy])
        cursor = a.axvline(t0 / div, color="0.5", linewidth=0.8)
        lines.append((ln, cursor, column))
    ax_t.set_xlabel(f"simulated time ({unit})")
    ax_s.legend(loc="lower right", fontsize=8)
    fig.suptitle(f"{LABELS[strategy]}, seed {summary['seed']} — {os.path.basename(os.path.normpath(run_dir))}",
                 fontsize=11)

    gif = out.lower().endswith(".gif") or shutil.which("ffmpeg") is None
    if gif and not out.lower().endswith(".gif"):
        out = os.path.splitext(out)[0] + ".gif"
        print(f"animate: ffmpeg not found; writing an animated GIF instead: {out}", file=log)
    if gif:
        writer = animation.PillowWriter(fps=fps)
    else:
        writer = animation.FFMpegWriter(fps=fps, codec="libx264",
                                        extra_args=["-pix_fmt", "yuv420p", "-crf", "30",
                                                    "-preset", "slow"])
    tmp = out + ".tmp" + os.path.splitext(out)[1]
    wall0 = time.time()
    with writer.saving(fig, tmp, dpi):
        for k, t in enumerate(times):
            if replay.apply(t):
                img.set_data(top_view(replay, ceiling_cut, floor_cut))
            sel = traj["t"] <= t
            path_line.set_data(traj["x"][sel], traj["y"][sel])
            recent = sel & (traj["t"] >= t - TRAIL)
            trail_line.set_data(traj["x"][recent], traj["y"][recent])
            x, y, yaw = interp_pose(traj, t)
            vehicle.set_data([x], [y])
            vehicle.set_marker((3, 0, math.degrees(yaw) - 90))
            tof_patch.set_xy(wedge(x, y, yaw, tof_fov, tof_rng))
            th_patch.set_xy(wedge(x, y, yaw, th_fov, th_rng))
            found = 0
            for (name, _kind, pos, ft), m, lab in zip(sources, person_marks, person_labels):
                if ft is not None and ft <= t:
                    found += 1
                    m.set_markerfacecolor("#2ca02c")
                    lab.set_text(f"{name} {ft:.0f} s")
            sel_e = entropy["t"] <= t
            for ln, cursor, column in lines:
                ln.set_data(entropy["t"][sel_e] / div, entropy[column][sel_e])
                cursor.set_xdata([t / div, t / div])
            title.set_text(f"t = {t:6.1f} s   map at {replay.t:.0f} s   found {found}/"
                           f"{len(sources)}")
            writer.grab_frame()
            if n_frames >= 10 and (k + 1) % max(1, n_frames // 10) == 0 or k + 1 == n_frames:
                el = time.time() - wall0
                print(f"animate: frame {k + 1}/{n_frames} ({el:.0f} s, about "
                      f"{el / (k + 1) * (n_frames - k - 1):.0f} s left)", file=log, flush=True)
    plt.close(fig)
    os.replace(tmp, out)
    return out, n_frames


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("run_dir", help="a run folder recorded with run.record_map_every > 0")
    p.add_argument("--out", help="the video (.mp4, or .gif; default RUN_DIR/run.mp4)")
    p.add_argument("--speed", type=float, default=20.0,
                   help="simulated seconds per video second (default 20)")
    p.add_argument("--fps", type=int, default=10, help="frames per second (default 10)")
    p.add_argument("--start", type=float, help="first simulated second (default: the run's)")
    p.add_argument("--end", type=float, help="last simulated second (default: the run's)")
    p.add_argument("--dpi", type=int, default=80, help="pixels per inch of the 12 x 5.4 in "
                                                      "frame (default 80: 960 x 432)")
    a = p.parse_args(argv)
    if not a.speed > 0 or a.fps < 1 or a.dpi < 20:
        print("error: --speed must be > 0, --fps >= 1, --dpi >= 20", file=sys.stderr)
        return 2
    out = a.out or os.path.join(a.run_dir, "run.mp4")
    t0 = time.time()
    try:
        out, n = animate(a.run_dir, out, a.speed, a.fps, a.start, a.end, a.dpi)
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return e.code
    except (OSError, RuntimeError) as e:
        print(f"error: cannot write the video: {e}", file=sys.stderr)
        return 1
    print(f"wrote {out} ({n} frames, {os.path.getsize(out) / 1e6:.2f} MB, "
          f"{time.time() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
