#!/usr/bin/python3
"""Shared helpers for the mmexplore sweep, plot and regression scripts.

Two uses:
  * a library (imported by plot_entropy.py, plot_trajectories.py, check_regression.py):
    reading run folders (entropy.csv, trajectory.csv, summary.json, PLY files) with
    errors that name the file, and the run-list / skip rule of a sweep;
  * a command line used by sweep.sh and sweep_slurm.sh (run it with /usr/bin/python3):

      mmx_runs.py plan    --out SWEEP_DIR [--strategies ..] [--seeds ..] [--grid K=V1,V2 ..]
                          [--set K=V ..] [--duration S] [--config FILE] [--runner EXE]
                          [--threads N] [--dry-run] [--list] [--validate]
      mmx_runs.py run-one SWEEP_DIR INDEX
      mmx_runs.py summarize SWEEP_DIR --joblog FILE --skipped N [--interrupted]
      mmx_runs.py status  SWEEP_DIR

The skip rule: a run folder whose summary.json parses and has "complete": true is a finished
run and is never run again; any other existing folder is unfinished and is re-run with
--force; a missing folder is run without --force.

Exit codes (as the runner's): 0 ok, 1 a run failed, 2 usage or bad sweep folder,
3 an input file that cannot be read or parsed, 130 interrupted.
"""

import argparse
import itertools
import json
import math
import os
import re
import shlex
import signal
import socket
import subprocess
import sys
import time

STRATEGIES = ("mi", "mi_mi", "cmi_mi")
# The paper's legend and colours (Fig. 3 caption): MI blue, MI+MI black, CMI+MI red.
LABELS = {"mi": "MI", "mi_mi": "MI+MI", "cmi_mi": "CMI+MI"}
COLORS = {"mi": "#1f3fbf", "mi_mi": "#000000", "cmi_mi": "#d01c1c"}

ENTROPY_COLUMNS = ("t", "frame", "spatial_entropy", "thermal_entropy", "spatial_gain",
                   "thermal_gain", "surface_coverage", "thermal_coverage", "thermal_rmse",
                   "sources_found")
TRAJECTORY_COLUMNS = ("t", "x", "y", "z", "yaw")
# plans.csv: the predicted gain of the part of each plan flown and the gain realised then.
PLAN_PREDICTION_COLUMNS = ("flown", "predicted_spatial_flown", "predicted_thermal_flown",
                           "realised_spatial", "realised_thermal")

RUN_LIST = "runs.tsv"      # one run a line: name TAB runner argument TAB ...
SWEEP_ENV = "sweep.env"    # bash-sourceable: MMX_SCRIPTS, MMX_RUNNER, MMX_CWD, MMX_THREADS
EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 3, 130


class InputError(Exception):
    """A problem with the user's input; `code` is the exit code (2 usage, 3 unreadable file)."""

    def __init__(self, message, code=EXIT_INPUT):
        super().__init__(message)
        self.code = code


def fail(message, code):
    print(f"error: {message}", file=sys.stderr)
    sys.exit(code)


# ---------------------------------------------------------------------------------------
# Reading run outputs

def read_csv(path, required=(), text=()):
    """Reads a numeric CSV with a header line into {column: float64 array}.

    Columns named in `required` must exist; every cell of every other column than those
    named in `text` must be a number (an empty cell, 'nan' or 'NaN' reads as NaN); `text`
    columns are kept as arrays of strings. Extra columns are kept. Raises InputError (exit 3)
    naming the file, line and column of the first problem.
    """
    import numpy as np

    try:
        with open(path, "r", encoding="utf-8", newline="") as f:
            lines = f.read().splitlines()
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"{path}: cannot read: {e}")
    lines = [ln for ln in lines if ln.strip() != ""]
    if not lines:
        raise InputError(f"{path}: empty file (expected a header line)")
    header = [h.strip() for h in lines[0].split(",")]
    if len(set(header)) != len(header):
        raise InputError(f"{path}:1: duplicate column names in header")
    missing = [c for c in required if c not in header]
    if missing:
        raise InputError(f"{path}:1: missing column(s) {', '.join(missing)} "
                         f"(header has: {', '.join(header)})")
    values = []
    for lineno, line in enumerate(lines[1:], start=2):
        cells = line.split(",")
        if len(cells) != len(header):
            raise InputError(f"{path}:{lineno}: {len(cells)} fields, header has {len(header)}")
        row = []
        for name, cell in zip(header, cells):
            cell = cell.strip()
            if name in text:
                row.append(cell)
                continue
            if cell == "":
                row.append(math.nan)
                continue
            try:
                row.append(float(cell))
            except ValueError:
                raise InputError(f"{path}:{lineno}: column '{name}': not a number: {cell!r}")
        values.append(row)
    columns = list(zip(*values)) if values else [()] * len(header)
    return {name: np.array(col, dtype=str if name in text else np.float64)
            for name, col in zip(header, columns)}


def check_time_column(path, table, column="t"):
    """The time column must be finite and strictly increasing."""
    import numpy as np

    t = table[column]
    if t.size == 0:
        raise InputError(f"{path}: no data rows")
    if not np.all(np.isfinite(t)):
        bad = int(np.flatnonzero(~np.isfinite(t))[0])
        raise InputError(f"{path}:{bad + 2}: column '{column}' is not finite")
    if t.size > 1 and not np.all(np.diff(t) > 0):
        bad = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1
        raise InputError(f"{path}:{bad + 2}: column '{column}' is not strictly increasing "
                         f"({t[bad - 1]} then {t[bad]})")


def read_entropy(run_dir):
    path = os.path.join(run_dir, "entropy.csv")
    table = read_csv(path, ENTROPY_COLUMNS)
    check_time_column(path, table)
    return table


def read_plans(run_dir):
    """plans.csv of a run: `mode` as strings, every other column as numbers. None when the
    run has no plans.csv or one without the prediction columns (a run written before they
    existed)."""
    path = os.path.join(run_dir, "plans.csv")
    if not os.path.isfile(path):
        return None
    table = read_csv(path, ("t", "mode"), text=("mode",))
    if any(c not in table for c in PLAN_PREDICTION_COLUMNS):
        return None
    check_time_column(path, table)
    return table


def read_trajectory(run_dir):
    path = os.path.join(run_dir, "trajectory.csv")
    table = read_csv(path, TRAJECTORY_COLUMNS)
    check_time_column(path, table)
    return table


def read_summary(run_dir):
    """Reads summary.json and checks the types of the keys the scripts use."""
    path = os.path.join(run_dir, "summary.json")
    try:
        with open(path, "r", encoding="utf-8") as f:
            summary = json.load(f)
    except OSError as e:
        raise InputError(f"{path}: cannot read: {e}")
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise InputError(f"{path}: not valid JSON: {e}")
    if not isinstance(summary, dict):
        raise InputError(f"{path}: expected a JSON object at the top level")
    strategy = summary.get("strategy")
    if strategy not in STRATEGIES:
        raise InputError(f"{path}: \"strategy\" must be one of {', '.join(STRATEGIES)}, "
                         f"got {strategy!r}")
    if not isinstance(summary.get("complete"), bool):
        raise InputError(f"{path}: \"complete\" must be true or false")
    seed = summary.get("seed")
    if not isinstance(seed, int) or isinstance(seed, bool):
        raise InputError(f"{path}: \"seed\" must be an integer, got {seed!r}")
    return summary


def summary_sources(summary, path="summary.json"):
    """The people/heat sources of a summary: [(name, kind, (x, y, z), first_found_t)]."""
    out = []
    sources = summary.get("sources", [])
    if not isinstance(sources, list):
        raise InputError(f"{path}: \"sources\" must be a list")
    for i, s in enumerate(sources):
        try:
            pos = [float(v) for v in s["position"]]
            if len(pos) != 3:
                raise ValueError("position needs 3 numbers")
            found = s.get("first_found_t")
            found = None if found is None else float(found)
            out.append((str(s.get("name", f"source {i}")), str(s.get("kind", "")),
                        tuple(pos), found))
        except (KeyError, TypeError, ValueError) as e:
            raise InputError(f"{path}: sources[{i}] malformed: {e}")
    return out


def run_status(run_dir):
    """'complete', 'incomplete' (folder exists, not a finished run) or 'absent'."""
    if not os.path.isdir(run_dir):
        return "absent"
    try:
        with open(os.path.join(run_dir, "summary.json"), "r", encoding="utf-8") as f:
            summary = json.load(f)
    except (OSError, ValueError):
        return "incomplete"
    if isinstance(summary, dict) and summary.get("complete") is True:
        return "complete"
    return "incomplete"


def find_run_dirs(root):
    """Run folders under `root` (a folder holding entropy.csv or summary.json), sorted.

    `root` itself counts when it is a run folder. Folders named logs/ are not searched.
    """
    if not os.path.isdir(root):
        raise InputError(f"{root}: not a folder", EXIT_USAGE)
    found = []
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = sorted(d for d in dirnames if d != "logs" and not d.startswith("."))
        if "entropy.csv" in filenames or "summary.json" in filenames:
            found.append(dirpath)
            dirnames[:] = []  # a run folder holds no runs
    return sorted(found)


def variant_of(run_dir, root):
    """The grid part of a sweep run name: 'cmi_mi/seed_001__a=1' -> 'a=1'; '' if none."""
    name = os.path.basename(os.path.normpath(run_dir))
    return name.split("__", 1)[1] if "__" in name else ""


class Run:
    """A finished (or, when asked for, unfinished) run folder loaded for plotting."""

    def __init__(self, path, summary, entropy):
        self.path = path
        self.summary = summary
        self.entropy = entropy
        self.strategy = summary["strategy"]
        self.seed = summary["seed"]
        self.complete = summary["complete"]


def collect_runs(root, include_incomplete=False, need_entropy=True, log=None):
    """(runs, skipped) under `root`: the loaded Runs and [(folder, why)] of the others.

    As load_runs, but an empty result is not an error and the skipped runs are returned
    (for scripts that must count and list them) as well as noted on `log`.
    """
    log = log or sys.stderr
    dirs = find_run_dirs(root)
    if not dirs:
        raise InputError(f"{root}: no run folders (no entropy.csv or summary.json below it)",
                         EXIT_USAGE)
    runs, skipped = [], []
    for d in dirs:
        if not os.path.exists(os.path.join(d, "summary.json")):
            skipped.append((d, "no summary.json (unfinished or not a run)"))
            continue
        summary = read_summary(d)
        if not summary["complete"] and not include_incomplete:
            skipped.append((d, "\"complete\": false"))
            continue
        entropy = read_entropy(d) if need_entropy else None
        if summary.get("crashed") is True:
            print(f"note: {d} crashed ({summary.get('crash', 'no reason given')}); its curves "
                  f"end at {summary.get('sim_seconds', '?')} s", file=log)
        runs.append(Run(d, summary, entropy))
    for d, why in skipped:
        print(f"note: skipping {d}: {why}", file=log)
    return runs, skipped


def load_runs(root, include_incomplete=False, need_entropy=True, log=None):
    """Loads every run under `root`; notes skipped unfinished runs on `log`.

    Raises InputError(exit 2) when there is no usable run at all and InputError(exit 3) for a
    malformed file of a run that would be used.
    """
    runs, _skipped = collect_runs(root, include_incomplete, need_entropy, log)
    if not runs:
        dirs = find_run_dirs(root)
        hint = "" if include_incomplete else " (use --include-incomplete to plot unfinished runs)"
        raise InputError(f"{root}: no finished runs among {len(dirs)} run folder(s){hint}",
                         EXIT_USAGE)
    return runs


def sweep_parser(doc, out_default):
    """The command line of a script on a sweep: SWEEP_DIR and --out (default `out_default`)."""
    p = argparse.ArgumentParser(description=doc.split("\n\n")[0])
    p.add_argument("sweep_dir", help="a sweep folder (or any folder holding run folders)")
    p.add_argument("--out", help=f"where to write (default: {out_default})")
    return p


# ---------------------------------------------------------------------------------------
# map_changes.bin (run.record_map_every; the format is in include/mmx/experiment/map_recorder.hpp)

MAP_CHANGES_MAGIC = b"MMXMAPC1"


def read_map_changes(path):
    """Reads map_changes.bin: (header, records).

    header: {"dims": (nx, ny, nz), "origin": (x, y, z), "resolution": r,
    "occupied_log_odds": l, "free_log_odds": l}; records: [(t, index, log_odds, temperature,
    flags)] with numpy arrays (flat cell index, x fastest; temperature NaN = none; flags bit 0
    known, bit 1 temperature, bit 2 has held a return, bit 3 hit again while occupied: a surface).
    Raises InputError naming the file.
    """
    import numpy as np

    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise InputError(f"{path}: cannot read: {e}")
    if len(data) < 60 or data[:8] != MAP_CHANGES_MAGIC:
        raise InputError(f"{path}: not a map_changes.bin file (no MMXMAPC1 header)")
    dims = tuple(int(v) for v in np.frombuffer(data, "<i4", 3, 8))
    origin = tuple(float(v) for v in np.frombuffer(data, "<f8", 3, 20))
    res = float(np.frombuffer(data, "<f8", 1, 44)[0])
    occ, free = (float(v) for v in np.frombuffer(data, "<f4", 2, 52))
    header = {"dims": dims, "origin": origin, "resolution": res, "occupied_log_odds": occ,
              "free_log_odds": free}
    cell = np.dtype([("index", "<u4"), ("log_odds", "<f4"), ("temperature", "<f4"),
                     ("flags", "u1")])
    records, pos, n_cells = [], 60, dims[0] * dims[1] * dims[2]
    while pos < len(data):
        if pos + 12 > len(data):
            raise InputError(f"{path}: truncated record header at byte {pos}")
        t = float(np.frombuffer(data, "<f8", 1, pos)[0])
        n = int(np.frombuffer(data, "<u4", 1, pos + 8)[0])
        pos += 12
        if pos + n * cell.itemsize > len(data):
            raise InputError(f"{path}: truncated record at t = {t} s")
        c = np.frombuffer(data, cell, n, pos)
        pos += n * cell.itemsize
        if n and int(c["index"].max()) >= n_cells:
            raise InputError(f"{path}: cell index out of range in the record at t = {t} s")
        records.append((t, c["index"].astype(np.int64), c["log_odds"].copy(),
                        c["temperature"].copy(), c["flags"].copy()))
    return header, records


# ---------------------------------------------------------------------------------------
# PLY (ascii, binary_little_endian, binary_big_endian), read with numpy

_PLY_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1",
    "short": "i2", "int16": "i2", "ushort": "u2", "uint16": "u2",
    "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}


def read_ply(path):
    """Reads a PLY file into {element name: {property: array}}.

    Scalar properties become 1-D arrays; a list property (e.g. a face's vertex_indices)
    becomes a 2-D array when every list has the same length (triangles) and a Python list of
    arrays otherwise. Raises InputError naming the file.
    """
    import numpy as np

    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise InputError(f"{path}: cannot read: {e}")
    end = data.find(b"end_header")
    if not data.startswith(b"ply") or end < 0:
        raise InputError(f"{path}: not a PLY file (no 'ply' magic or no end_header)")
    nl = data.find(b"\n", end)
    body_start = len(data) if nl < 0 else nl + 1
    header = data[:end].decode("ascii", "replace").splitlines()
    fmt, elements = None, []
    for lineno, line in enumerate(header, start=1):
        words = line.split()
        if not words or words[0] in ("ply", "comment", "obj_info"):
            continue
        if words[0] == "format" and len(words) >= 2:
            fmt = words[1]
        elif words[0] == "element" and len(words) == 3:
            elements.append((words[1], int(words[2]), []))
        elif words[0] == "property" and elements:
            if words[1] == "list" and len(words) == 5:
                if words[2] not in _PLY_TYPES or words[3] not in _PLY_TYPES:
                    raise InputError(f"{path}: header line {lineno}: unknown type in {line!r}")
                elements[-1][2].append((words[4], "list", words[2], words[3]))
            elif len(words) == 3 and words[1] in _PLY_TYPES:
                elements[-1][2].append((words[2], "scalar", words[1], None))
            else:
                raise InputError(f"{path}: header line {lineno}: cannot parse {line!r}")
        else:
            raise InputError(f"{path}: header line {lineno}: cannot parse {line!r}")
    if fmt not in ("ascii", "binary_little_endian", "binary_big_endian"):
        raise InputError(f"{path}: unsupported PLY format {fmt!r}")
    result = {}
    if fmt == "ascii":
        tokens = data[body_start:].split()
        pos = 0
        for name, count, props in elements:
            cols = {p[0]: [] for p in props}
            try:
                for _ in range(count):
                    for pname, kind, t, _it in props:
                        if kind == "scalar":
                            cols[pname].append(float(tokens[pos]))
                            pos += 1
                        else:
                            n = int(tokens[pos])
                            cols[pname].append([float(v) for v in tokens[pos + 1:pos + 1 + n]])
                            pos += 1 + n
            except (IndexError, ValueError):
                raise InputError(f"{path}: ascii body ends early or is malformed in element "
                                 f"'{name}'")
            out = {}
            for pname, kind, t, it in props:
                if kind == "scalar":
                    out[pname] = np.array(cols[pname], dtype=_PLY_TYPES[t])
                else:
                    out[pname] = _list_array(cols[pname], _PLY_TYPES[it])
            result[name] = out
        return result
    endian = "<" if fmt == "binary_little_endian" else ">"
    offset = body_start
    for name, count, props in elements:
        if all(kind == "scalar" for _n, kind, _t, _i in props):
            dtype = np.dtype([(p[0], endian + _PLY_TYPES[p[2]]) for p in props])
            need = dtype.itemsize * count
            if offset + need > len(data):
                raise InputError(f"{path}: binary body too short for element '{name}'")
            arr = np.frombuffer(data, dtype=dtype, count=count, offset=offset)
            offset += need
            result[name] = {p[0]: arr[p[0]].copy() for p in props}
            continue
        result[name], offset = _read_binary_lists(path, data, offset, name, count, props, endian)
    return result


def _list_array(lists, dtype):
    import numpy as np

    lengths = {len(v) for v in lists}
    if len(lengths) <= 1:
        n = lengths.pop() if lengths else 0
        return np.array(lists, dtype=dtype).reshape(len(lists), n)
    return [np.array(v, dtype=dtype) for v in lists]


def _read_binary_lists(path, data, offset, name, count, props, endian):
    """An element with list properties: fast path when every list has the first's length."""
    import numpy as np

    def fixed_dtype(n):
        fields = []
        for pname, kind, t, it in props:
            if kind == "scalar":
                fields.append((pname, endian + _PLY_TYPES[t]))
            else:
                fields.append((pname + "#n", endian + _PLY_TYPES[t]))
                fields.append((pname, endian + _PLY_TYPES[it], (n,)))
        return np.dtype(fields)

    if count == 0:
        return {p[0]: np.zeros(0) for p in props}, offset
    # Guess the list lengths from the first record, then verify every count field.
    probe, firsts = offset, []
    for pname, kind, t, it in props:
        size = np.dtype(_PLY_TYPES[t]).itemsize
        if probe + size > len(data):
            raise InputError(f"{path}: binary body too short for element '{name}'")
        value = np.frombuffer(data, dtype=endian + _PLY_TYPES[t], count=1, offset=probe)[0]
        if kind == "list":
            firsts.append(int(value))
            probe += size + int(value) * np.dtype(_PLY_TYPES[it]).itemsize
        else:
            probe += size
    if len(set(firsts)) == 1:
        dtype = fixed_dtype(firsts[0])
        need = dtype.itemsize * count
        if offset + need <= len(data):
            arr = np.frombuffer(data, dtype=dtype, count=count, offset=offset)
            if all(np.all(arr[p[0] + "#n"] == firsts[0]) for p in props if p[1] == "list"):
                out = {p[0]: arr[p[0]].copy() for p in props}
                return out, offset + need
    # General case: record by record.
    cols = {p[0]: [] for p in props}
    try:
        for _ in range(count):
            for pname, kind, t, it in props:
                st = np.dtype(endian + _PLY_TYPES[t])
                value = np.frombuffer(data, dtype=st, count=1, offset=offset)[0]
                offset += st.itemsize
                if kind == "scalar":
                    cols[pname].append(value)
                else:
                    itt = np.dtype(endian + _PLY_TYPES[it])
                    n = int(value)
                    cols[pname].append(np.frombuffer(data, dtype=itt, count=n, offset=offset))
                    offset += n * itt.itemsize
    except ValueError:
        raise InputError(f"{path}: binary body too short for element '{name}'")
    out = {}
    for pname, kind, t, it in props:
        out[pname] = (np.array(cols[pname], dtype=_PLY_TYPES[t]) if kind == "scalar"
                      else _list_array([list(v) for v in cols[pname]], _PLY_TYPES[it]))
    return out, offset


# ---------------------------------------------------------------------------------------
# The run list of a sweep

def parse_seeds(text):
    """'1-10', '1,2,5', '0-4,10' -> sorted unique list of ints >= 0."""
    seeds = set()
    for part in text.split(","):
        part = part.strip()
        m = re.fullmatch(r"(\d+)(?:-(\d+))?", part)
        if not m:
            raise InputError(f"--seeds: cannot parse {part!r} (expected e.g. 1-10 or 1,2,5)",
                             EXIT_USAGE)
        lo = int(m.group(1))
        hi = int(m.group(2)) if m.group(2) is not None else lo
        if hi < lo:
            raise InputError(f"--seeds: empty range {part!r}", EXIT_USAGE)
        seeds.update(range(lo, hi + 1))
    return sorted(seeds)


def parse_strategies(text):
    out = []
    for s in text.split(","):
        s = s.strip()
        if s not in STRATEGIES:
            raise InputError(f"--strategies: unknown strategy {s!r} "
                             f"(known: {', '.join(STRATEGIES)})", EXIT_USAGE)
        if s not in out:
            out.append(s)
    return out


def parse_grid(items):
    """['map.resolution=0.1,0.05', 'a=1'] -> [('map.resolution', ['0.1', '0.05']), ('a', ['1'])]."""
    grid, keys = [], set()
    for item in items:
        key, sep, values = item.partition("=")
        key = key.strip()
        vals = [v.strip() for v in values.split(",")]
        if not sep or not key or any(v == "" for v in vals):
            raise InputError(f"--grid: expected KEY=V1,V2,... got {item!r}", EXIT_USAGE)
        if key in keys:
            raise InputError(f"--grid: key {key!r} given twice", EXIT_USAGE)
        keys.add(key)
        grid.append((key, vals))
    return grid


def _name_part(text):
    """A value as it appears in a folder name: anything but [A-Za-z0-9._+-] becomes '_'."""
    return re.sub(r"[^A-Za-z0-9._+\-]", "_", text)


def make_run_list(strategies, seeds, grid=(), sets=(), duration=None, config=None):
    """[(name, [runner args without --out/--force])], strategies outermost, then grid, seeds.

    Names: <strategy>/seed_<NNN>[__key=value...], NNN zero-padded to 3 digits (more if the
    largest seed needs it). A '{strategy}' in `config` becomes each run's strategy.
    """
    width = max(3, len(str(max(seeds)))) if seeds else 3
    for s in sets:
        if "=" not in s or s.startswith("="):
            raise InputError(f"--set: expected KEY=VALUE, got {s!r}", EXIT_USAGE)
    grid_keys = {k for k, _v in grid}
    for s in sets:
        if s.split("=", 1)[0] in grid_keys:
            raise InputError(f"--set {s!r}: the key is also in --grid", EXIT_USAGE)
    runs, names = [], {}
    combos = list(itertools.product(*[[(k, v) for v in vals] for k, vals in grid]))
    for strategy in strategies:
        for combo in combos:
            for seed in seeds:
                name = f"{strategy}/seed_{seed:0{width}d}"
                name += "".join(f"__{_name_part(k)}={_name_part(v)}" for k, v in combo)
                args = ["--strategy", strategy, "--seed", str(seed)]
                if config is not None:
                    args += ["--config", config.replace("{strategy}", strategy)]
                if duration is not None:
                    args += ["--duration", duration]
                for s in sets:
                    args += ["--set", s]
                for k, v in combo:
                    args += ["--set", f"{k}={v}"]
                if name in names:
                    raise InputError(f"--grid: values {names[name]} and {combo} give the same "
                                     f"folder name {name!r}", EXIT_USAGE)
                names[name] = combo
                runs.append((name, args))
    return runs


def write_run_list(sweep_dir, runs):
    path = os.path.join(sweep_dir, RUN_LIST)
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        for name, args in runs:
            if any("\t" in a or "\n" in a for a in [name] + args):
                raise InputError(f"run {name}: arguments may not contain tabs or newlines",
                                 EXIT_USAGE)
            f.write("\t".join([name] + args) + "\n")
    os.replace(tmp, path)
    return path


def read_run_list(sweep_dir):
    path = os.path.join(sweep_dir, RUN_LIST)
    try:
        with open(path, "r", encoding="utf-8") as f:
            lines = [ln.rstrip("\n") for ln in f if ln.strip()]
    except OSError as e:
        raise InputError(f"{path}: cannot read the run list ({e}); "
                         f"make it with scripts/sweep.sh --list", EXIT_USAGE)
    runs = []
    for i, ln in enumerate(lines, start=1):
        fields = ln.split("\t")
        if not fields[0] or "--strategy" not in fields:
            raise InputError(f"{path}:{i}: not a run line", EXIT_INPUT)
        runs.append((fields[0], fields[1:]))
    return runs


def write_sweep_env(sweep_dir, scripts, runner, cwd, threads):
    path = os.path.join(sweep_dir, SWEEP_ENV)
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write("# Written by scripts/sweep.sh; read by scripts/sweep_slurm.sh.\n")
        for k, v in (("MMX_SCRIPTS", scripts), ("MMX_RUNNER", runner), ("MMX_CWD", cwd),
                     ("MMX_THREADS", str(threads))):
            f.write(f"{k}={shlex.quote(v)}\n")
    os.replace(tmp, path)


def runner_command(runner, sweep_dir, name, args, status):
    cmd = [runner, "run"] + args + ["--out", os.path.join(sweep_dir, name)]
    if status == "incomplete":
        cmd.append("--force")
    return cmd


def compress_indices(indices):
    """[1,2,3,5,7,8] -> '1-3,5,7-8' (a Slurm --array list)."""
    parts, i = [], 0
    indices = sorted(indices)
    while i < len(indices):
        j = i
        while j + 1 < len(indices) and indices[j + 1] == indices[j] + 1:
            j += 1
        parts.append(str(indices[i]) if i == j else f"{indices[i]}-{indices[j]}")
        i = j + 1
    return ",".join(parts)


# ---------------------------------------------------------------------------------------
# Commands

def cmd_plan(a):
    strategies = parse_strategies(a.strategies)
    seeds = parse_seeds(a.seeds)
    grid = parse_grid(a.grid)
    config = None
    if a.config is not None:
        config = os.path.abspath(a.config)
        for strategy in strategies:
            path = config.replace("{strategy}", strategy)
            if not os.path.isfile(path):
                raise InputError(f"--config {a.config}: no such file {path}", EXIT_INPUT)
    if a.duration is not None:
        try:
            if not float(a.duration) > 0:
                raise ValueError
        except ValueError:
            raise InputError(f"--duration: expected a positive number of seconds, "
                             f"got {a.duration!r}", EXIT_USAGE)
    runs = make_run_list(strategies, seeds, grid, a.set, a.duration, config)
    sweep_dir = os.path.abspath(a.out)
    statuses = [run_status(os.path.join(sweep_dir, name)) for name, _ in runs]
    if a.dry_run:
        verbs = {"absent": "run   ", "incomplete": "rerun ", "complete": "skip  "}
        for (name, args), st in zip(runs, statuses):
            cmd = runner_command(a.runner, sweep_dir, name, args, st)
            print(f"{verbs[st]} {name}\t{shlex.join(cmd)}")
        counts = {k: statuses.count(k) for k in ("absent", "incomplete", "complete")}
        print(f"dry run: {len(runs)} runs: {counts['absent']} to run, {counts['incomplete']} "
              f"to re-run with --force (unfinished), {counts['complete']} to skip (complete)",
              file=sys.stderr)
        return EXIT_OK
    if a.validate:
        code = validate_configs(a.runner, runs)
        if code != EXIT_OK:
            return code
    os.makedirs(os.path.join(sweep_dir, "logs"), exist_ok=True)
    write_run_list(sweep_dir, runs)
    write_sweep_env(sweep_dir, a.scripts, a.runner, os.path.abspath(a.cwd), a.threads)
    todo = [i for i, st in enumerate(statuses, start=1) if st != "complete"]
    with open(os.path.join(sweep_dir, "todo.txt"), "w", encoding="utf-8") as f:
        f.write("".join(f"{i}\n" for i in todo))
    if a.list:
        for name, args in runs:
            print(shlex.join([name] + args))
    print(f"{len(runs)} runs in {os.path.join(sweep_dir, RUN_LIST)}: {len(todo)} to run, "
          f"{len(runs) - len(todo)} complete (skipped)", file=sys.stderr)
    return EXIT_OK


def validate_configs(runner, runs):
    """`runner validate` once per distinct --config/--set combination of the run list.

    A misspelled --set or --grid key is then one clear error before anything starts, not the
    same failure in every run. Returns 0, or the runner's exit code after printing its errors.
    """
    seen = set()
    for name, args in runs:
        key = tuple((a, args[i + 1]) for i, a in enumerate(args[:-1])
                    if a in ("--config", "--set"))
        if key in seen:
            continue
        seen.add(key)
        cmd = [runner, "validate"]
        for option, value in key:
            cmd += [option, value]
        try:
            r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                               stdin=subprocess.DEVNULL, text=True, timeout=120)
        except (OSError, subprocess.TimeoutExpired) as e:
            print(f"error: cannot validate the config with {runner}: {e}", file=sys.stderr)
            return EXIT_FAILED
        if r.returncode != 0:
            print(f"error: the config of {name} (and of every run with the same --set) does "
                  f"not validate:\n  {shlex.join(cmd)}\n{r.stderr.rstrip()}", file=sys.stderr)
            return r.returncode if r.returncode in (EXIT_USAGE, EXIT_INPUT) else EXIT_FAILED
    return EXIT_OK


def _load_env(sweep_dir):
    env = {}
    path = os.path.join(sweep_dir, SWEEP_ENV)
    try:
        with open(path, "r", encoding="utf-8") as f:
            for line in f:
                if "=" in line and not line.startswith("#"):
                    k, v = line.rstrip("\n").split("=", 1)
                    env[k] = shlex.split(v)[0] if v else ""
    except OSError as e:
        raise InputError(f"{path}: cannot read ({e}); make it with scripts/sweep.sh --list",
                         EXIT_USAGE)
    return env


def cmd_run_one(a):
    sweep_dir = os.path.abspath(a.sweep_dir)
    runs = read_run_list(sweep_dir)
    if not 1 <= a.index <= len(runs):
        raise InputError(f"run index {a.index} out of range 1..{len(runs)}", EXIT_USAGE)
    env_file = _load_env(sweep_dir)
    runner = a.runner or env_file.get("MMX_RUNNER")
    cwd = a.cwd or env_file.get("MMX_CWD") or os.getcwd()
    threads = a.threads or env_file.get("MMX_THREADS") or "1"
    name, args = runs[a.index - 1]
    out = os.path.join(sweep_dir, name)
    status = run_status(out)
    if status == "complete":
        print(f"skipped {name} (complete)")
        return EXIT_OK
    if not runner or not os.access(runner, os.X_OK):
        print(f"FAILED  {name}: runner {runner!r} is not an executable file")
        return EXIT_USAGE
    cmd = runner_command(runner, sweep_dir, name, args, status)
    log_path = os.path.join(sweep_dir, "logs", name + ".log")
    os.makedirs(os.path.dirname(log_path), exist_ok=True)
    os.makedirs(os.path.dirname(out), exist_ok=True)
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    child = None

    # The runner gets SIGINT from the terminal itself; a SIGTERM (GNU parallel, Slurm)
    # is passed on, so that the runner writes "complete": false and exits 130.
    def on_term(signum, _frame):
        if child is not None and child.poll() is None:
            child.send_signal(signum)

    signal.signal(signal.SIGINT, lambda _s, _f: None)
    signal.signal(signal.SIGTERM, on_term)
    start = time.time()
    with open(log_path, "a", encoding="utf-8") as log:
        log.write(f"# {time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime())} on "
                  f"{socket.gethostname()} in {cwd} (OMP_NUM_THREADS={threads})\n"
                  f"# {shlex.join(cmd)}\n")
        log.flush()
        try:
            child = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, cwd=cwd,
                                     env=env, stdin=subprocess.DEVNULL)
        except OSError as e:
            log.write(f"# cannot start the runner: {e}\n")
            print(f"FAILED  {name}: cannot start {runner}: {e}")
            return EXIT_FAILED
        rc = child.wait()
        if rc < 0:
            rc = 128 - rc
        if rc == 0 and run_status(out) != "complete":
            log.write("# the runner exited 0 but summary.json is not \"complete\": true\n")
            rc = EXIT_FAILED
        log.write(f"# exit {rc} after {time.time() - start:.1f} s\n")
    if rc == 0:
        print(f"done    {name} ({time.time() - start:.1f} s)")
    else:
        print(f"FAILED  {name}: exit {rc}, log: {log_path}")
    return min(rc, 255)


def read_joblog(path):
    """GNU parallel's --joblog: [(seq, exitval, signal, command)]."""
    rows = []
    try:
        with open(path, "r", encoding="utf-8") as f:
            lines = f.read().splitlines()
    except OSError:
        return rows
    for line in lines[1:]:
        fields = line.split("\t")
        if len(fields) >= 9 and fields[0].isdigit():
            rows.append((int(fields[0]), int(fields[6]), int(fields[7]), fields[8]))
    return rows


def cmd_summarize(a):
    sweep_dir = os.path.abspath(a.sweep_dir)
    runs = read_run_list(sweep_dir)
    todo_path = os.path.join(sweep_dir, "todo.txt")
    with open(todo_path, "r", encoding="utf-8") as f:
        todo = [int(x) for x in f.read().split()]
    jobs = read_joblog(a.joblog)
    by_index = {}
    for _seq, exitval, sig, command in jobs:
        words = command.split()
        if words and words[-1].isdigit():
            by_index[int(words[-1])] = (exitval, sig)
    done, failed, interrupted, not_run = [], [], [], []
    for i in todo:
        name = runs[i - 1][0]
        if i not in by_index:
            # GNU parallel leaves the jobs it kills on an interrupt out of the joblog: the
            # folder says whether the run had started.
            status = run_status(os.path.join(sweep_dir, name))
            if status == "complete":
                done.append(name)
            elif status == "incomplete":
                interrupted.append(name)
            else:
                not_run.append(name)
            continue
        exitval, sig = by_index[i]
        if exitval == 0 and sig == 0:
            done.append(name)
        elif exitval == EXIT_INTERRUPTED or sig in (signal.SIGINT, signal.SIGTERM):
            interrupted.append(name)
        else:
            failed.append((name, exitval, sig))
    print(f"sweep {sweep_dir}: {len(runs)} runs: {len(done)} done, {a.skipped} skipped "
          f"(already complete), {len(failed)} failed, {len(interrupted)} interrupted, "
          f"{len(not_run)} not run")
    for name, exitval, sig in failed:
        how = f"signal {sig}" if sig else f"exit {exitval}"
        print(f"  failed: {name} ({how}); log: {os.path.join(sweep_dir, 'logs', name + '.log')}")
    for name in interrupted:
        print(f"  interrupted (unfinished): {name}")
    if not_run:
        print(f"  not run: {', '.join(not_run[:10])}{' ...' if len(not_run) > 10 else ''}")
    print(f"joblog: {a.joblog}")
    if failed:
        return EXIT_FAILED
    if interrupted or a.interrupted:
        return EXIT_INTERRUPTED
    if not_run:
        return EXIT_FAILED
    return EXIT_OK


def cmd_status(a):
    sweep_dir = os.path.abspath(a.sweep_dir)
    runs = read_run_list(sweep_dir)
    counts = {"complete": [], "incomplete": [], "absent": []}
    for name, _args in runs:
        counts[run_status(os.path.join(sweep_dir, name))].append(name)
    print(f"sweep {sweep_dir}: {len(runs)} runs: {len(counts['complete'])} complete, "
          f"{len(counts['incomplete'])} unfinished, {len(counts['absent'])} not started")
    for name in counts["incomplete"]:
        print(f"  unfinished: {name}")
    for name in counts["absent"]:
        print(f"  not started: {name}")
    return EXIT_OK if len(counts["complete"]) == len(runs) else EXIT_FAILED


def main(argv=None):
    p = argparse.ArgumentParser(prog="mmx_runs.py", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    pl = sub.add_parser("plan", help="write the run list of a sweep (or print it: --dry-run)")
    pl.add_argument("--out", required=True, help="the sweep folder")
    pl.add_argument("--strategies", default=",".join(STRATEGIES))
    pl.add_argument("--seeds", default="1-10")
    pl.add_argument("--grid", action="append", default=[], metavar="KEY=V1,V2")
    pl.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    pl.add_argument("--duration")
    pl.add_argument("--config")
    pl.add_argument("--runner", required=True)
    pl.add_argument("--scripts", default=os.path.dirname(os.path.abspath(__file__)))
    pl.add_argument("--cwd", default=os.getcwd())
    pl.add_argument("--threads", type=int, default=1)
    pl.add_argument("--dry-run", action="store_true")
    pl.add_argument("--list", action="store_true", help="also print the run list")
    pl.add_argument("--validate", action="store_true",
                    help="check each distinct config with `RUNNER validate` first")
    ro = sub.add_parser("run-one", help="run line INDEX (1-based) of SWEEP_DIR/runs.tsv")
    ro.add_argument("sweep_dir")
    ro.add_argument("index", type=int)
    ro.add_argument("--runner")
    ro.add_argument("--cwd")
    ro.add_argument("--threads")
    su = sub.add_parser("summarize", help="the done/skipped/failed summary of a sweep")
    su.add_argument("sweep_dir")
    su.add_argument("--joblog", required=True)
    su.add_argument("--skipped", type=int, default=0)
    su.add_argument("--interrupted", action="store_true")
    st = sub.add_parser("status", help="complete / unfinished / not started runs of a sweep")
    st.add_argument("sweep_dir")
    a = p.parse_args(argv)
    try:
        return {"plan": cmd_plan, "run-one": cmd_run_one, "summarize": cmd_summarize,
                "status": cmd_status}[a.command](a)
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return e.code


if __name__ == "__main__":
    sys.exit(main())
