#!/usr/bin/python3
"""A stand-in for `mmexplore run` (and `validate`) in the script tests: same arguments, exit
codes and output folder layout, synthetic curves (tests/scripts/synth_runs.py). Knobs, from
the environment:
  FAKE_LOG=FILE            append each command line (one JSON list a line)
  FAKE_FAIL_SEED=N         seed N exits 1 after creating its folder (summary.json missing)
  FAKE_INTERRUPT_SEED=N    seed N writes "complete": false and exits 130
  FAKE_THERMAL_SCALE=F     multiply thermal_gain by F (a regression to detect)
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import synth_runs  # noqa: E402


def main():
    if os.environ.get("FAKE_LOG"):
        with open(os.environ["FAKE_LOG"], "a") as f:
            f.write(json.dumps(sys.argv[1:]) + "\n")
    if sys.argv[1:] == ["--version"]:
        print("mmexplore 0.0.0-fake (fake)")
        return 0
    if sys.argv[1:2] == ["validate"]:
        # Like `mmexplore validate`: a --set key starting with "bogus" is an unknown key.
        args = sys.argv[2:]
        bad = [args[i + 1] for i, a in enumerate(args[:-1])
               if a == "--set" and args[i + 1].startswith("bogus")]
        for kv in bad:
            print(f"mmexplore: --set {kv}: unknown key '{kv.split('=')[0]}'", file=sys.stderr)
        return 2 if bad else 0
    if not sys.argv[1:] or sys.argv[1] != "run":
        print("usage: mmexplore run ...", file=sys.stderr)
        return 2
    p = argparse.ArgumentParser(prog="mmexplore run")
    p.add_argument("--strategy", default="cmi_mi", choices=["mi", "mi_mi", "cmi_mi"])
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--duration", type=float, default=60.0)
    p.add_argument("--config")
    p.add_argument("--out", required=True)
    p.add_argument("--set", action="append", default=[])
    p.add_argument("--force", action="store_true")
    p.add_argument("--quiet", action="store_true")
    try:
        a = p.parse_args(sys.argv[2:])
    except SystemExit as e:
        return 0 if e.code == 0 else 2
    if os.path.exists(a.out) and not a.force:
        print(f"error: {a.out} exists (use --force)", file=sys.stderr)
        return 2
    if str(a.seed) == os.environ.get("FAKE_FAIL_SEED"):
        os.makedirs(a.out, exist_ok=True)
        print("error: simulated runtime failure", file=sys.stderr)
        return 1
    interrupted = str(a.seed) == os.environ.get("FAKE_INTERRUPT_SEED")
    synth_runs.write_run(a.out, a.strategy, a.seed, a.duration, complete=not interrupted,
                         with_map=True)
    scale = float(os.environ.get("FAKE_THERMAL_SCALE", "1"))
    if scale != 1.0:
        path = os.path.join(a.out, "entropy.csv")
        lines = open(path).read().splitlines()
        header = lines[0].split(",")
        i = header.index("thermal_gain")
        out = [lines[0]]
        for ln in lines[1:]:
            cells = ln.split(",")
            cells[i] = f"{float(cells[i]) * scale:.6f}"
            out.append(",".join(cells))
        open(path, "w").write("\n".join(out) + "\n")
    if not a.quiet:
        print(f"t={a.duration:.1f} s done", file=sys.stderr)
    return 130 if interrupted else 0


if __name__ == "__main__":
    sys.exit(main())
