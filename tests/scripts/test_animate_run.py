"""scripts/animate_run.py and mmx_runs.read_map_changes on a synthetic recorded run: the
replay applies the records in order, the video has the frames asked for (MP4 via ffmpeg and
the GIF fallback), a run without a recording is a usage error."""

import os
import shutil
import struct
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SCRIPT = os.path.join(ROOT, "scripts", "animate_run.py")
sys.path.insert(0, os.path.join(ROOT, "scripts"))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402

import animate_run  # noqa: E402
import mmx_runs  # noqa: E402
import synth_runs  # noqa: E402

DIMS = (30, 40, 20)
ORIGIN = (-2.5, -3.5, -1.5)
RES = 0.2


def write_changes(path, records):
    """records: [(t, [(index, log_odds, temperature, flags)])], the documented format."""
    with open(path, "wb") as f:
        f.write(b"MMXMAPC1" + struct.pack("<3i", *DIMS) + struct.pack("<3d", *ORIGIN)
                + struct.pack("<d", RES) + struct.pack("<2f", 0.405, -0.2))
        for t, cells in records:
            f.write(struct.pack("<dI", t, len(cells)))
            for c in cells:
                f.write(struct.pack("<Iffb", *c))


def wall_cells(t):
    """Cells of the wall x = 0 m up to height t / 10 m, occupied, warm at the top."""
    out = []
    nx, ny, _nz = DIMS
    ix = int(round((0.0 - ORIGIN[0]) / RES))
    for iz in range(int(t)):
        for iy in range(5, ny - 5):
            out.append(((iz * ny + iy) * nx + ix, 2.0, 20.0 + iz, 3))
    return out


class AnimateTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="mmx_animate_")
        cls.run_dir = os.path.join(cls.tmp, "cmi_mi", "seed_001")
        synth_runs.write_run(cls.run_dir, "cmi_mi", 1, duration=10.0)
        # t = 0: the first rows of the wall; later records add rows and free one cell again.
        recs = [(0.0, wall_cells(2)), (4.0, wall_cells(6)[len(wall_cells(2)):]),
                (8.0, [(wall_cells(1)[0][0], -1.0, float("nan"), 1)])]
        write_changes(os.path.join(cls.run_dir, "map_changes.bin"), recs)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_replay_applies_the_records_in_order(self):
        r = animate_run.MapReplay(os.path.join(self.run_dir, "map_changes.bin"))
        self.assertEqual(r.header["dims"], DIMS)
        self.assertEqual(r.header["origin"], ORIGIN)
        r.apply(3.9)
        self.assertEqual(int(r.occupied().sum()), len(wall_cells(2)))
        r.apply(4.0)
        self.assertEqual(int(r.occupied().sum()), len(wall_cells(6)))
        r.apply(100.0)
        self.assertEqual(int(r.occupied().sum()), len(wall_cells(6)) - 1)
        first = wall_cells(1)[0][0]
        self.assertTrue(np.isnan(r.temperature[first]))
        self.assertEqual(r.flags[first], 1)
        img = animate_run.top_view(r, ceiling_cut=10.0, floor_cut=-10.0)
        self.assertEqual(img.shape, (DIMS[1], DIMS[0], 4))
        self.assertEqual(int((img[..., 3] > 0).sum()), DIMS[1] - 10)  # the wall's columns

    def test_truncated_file_is_an_input_error(self):
        path = os.path.join(self.tmp, "short.bin")
        with open(os.path.join(self.run_dir, "map_changes.bin"), "rb") as f:
            data = f.read()
        with open(path, "wb") as f:
            f.write(data[:-5])
        with self.assertRaises(mmx_runs.InputError):
            mmx_runs.read_map_changes(path)

    def _frames(self, path):
        if path.endswith(".gif"):
            from PIL import Image

            with Image.open(path) as img:
                return img.n_frames
        p = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                            "-show_entries", "stream=nb_read_frames,width,height",
                            "-of", "csv=p=0", path], stdout=subprocess.PIPE, text=True,
                           check=True)
        return int(p.stdout.strip().split(",")[-1])

    def test_video_has_the_frames_asked_for(self):
        self.assertIsNotNone(shutil.which("ffmpeg"), "ffmpeg is not installed (scripts/setup.sh)")
        for name in ("run.mp4", "run.gif"):
            out = os.path.join(self.tmp, name)
            p = subprocess.run([sys.executable, SCRIPT, self.run_dir, "--out", out, "--speed", "2.5",
                                "--fps", "2", "--dpi", "40"], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, timeout=300)
            self.assertEqual(p.returncode, 0, p.stderr)
            self.assertIn("animate: frame 9/9", p.stderr)
            # 0.2 .. 10 s at 2.5 s per video second, 2 frames per second: 9 frames.
            self.assertEqual(self._frames(out), 9)

    def test_run_without_recording_is_a_usage_error(self):
        bare = os.path.join(self.tmp, "bare")
        synth_runs.write_run(bare, "mi", 2, duration=5.0)
        p = subprocess.run([sys.executable, SCRIPT, bare, "--out", os.path.join(bare, "x.mp4")],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.assertEqual(p.returncode, 2)
        self.assertIn("record_map_every", p.stderr)


if __name__ == "__main__":
    unittest.main()
