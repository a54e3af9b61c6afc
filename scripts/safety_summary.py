#!/usr/bin/python3
"""Safety table of one or more sweep folders (scripts/sweep.sh layout).

    scripts/safety_summary.py SWEEP_DIR [SWEEP_DIR ...] [--pinned-share 0.1]
                              [--allow-emergency-stops] [--markdown FILE]

One row per sweep and strategy: runs, complete, crashed, pinned runs, recoveries, emergency
stops, checked stops (of them, in parentheses, those from within keep_margin of a blocked cell
that came no nearer to one: checked_stops_no_nearer; "-" for summaries without them),
fallbacks, pinned seconds (median and max), the longest pinned stretch, min_clearance
(min and median), the ground-truth surface cells the map held clear for flight
(surface_cells_clear_max, median and max; "-" for runs without it). A run is
*pinned* when its pinned_seconds (time after plans in which no candidate could translate the
vehicle) exceed --pinned-share of its simulated time. Exit 0 when every run is complete, none
crashed, none is pinned, none braked in an emergency stop (nothing feasible, the committed
motion blocked: a stop no check covered; --allow-emergency-stops only counts them) and every
min_clearance is > 0 and at least the run's feasibility.safety_margin; 1 otherwise (each such
run named on stderr); 2 usage; 3 unreadable.
"""
import argparse
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mmx_runs  # noqa: E402


def clear_cells(values):
    """"median / max" of the runs that report surface_cells_clear_max, "-" if none does."""
    known = [v for v in values if isinstance(v, (int, float))]
    if not known:
        return "-"
    return f"{statistics.median(known):.0f} / {max(known):.0f}"


def checked_stops(summaries):
    """"N (M)": checked stops and, of them, those checked to come no nearer; "-" when no run
    reports them (summaries written before they were counted)."""
    if not any("checked_stops" in s for s in summaries):
        return "-"
    n = sum(s.get("checked_stops", 0) for s in summaries)
    m = sum(s.get("checked_stops_no_nearer", 0) for s in summaries)
    return f"{n} ({m})"


def margin(summary):
    """feasibility.safety_margin of the run's resolved config (m), 0 when it is not there."""
    return summary.get("config", {}).get("feasibility", {}).get("safety_margin", 0.0)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweeps", nargs="+", help="sweep folders")
    ap.add_argument("--pinned-share", type=float, default=0.1,
                    help="share of a run's time above which it counts as pinned (default 0.1)")
    ap.add_argument("--allow-emergency-stops", action="store_true",
                    help="count emergency stops without failing on them (e.g. a scene whose "
                         "stops are a known problem)")
    ap.add_argument("--markdown", help="also write the table as Markdown to this file")
    args = ap.parse_args(argv)
    header = ["sweep", "strategy", "runs", "complete", "crashed", "pinned runs", "recoveries",
              "emergency stops", "checked stops (no nearer)", "fallbacks", "pinned s (median / max)", "longest pinned s (max)",
              "min_clearance m (min / median)", "max tracking error m",
              "global moves (median)", "surface coverage (median)",
              "surface cells clear for flight (median / max)"]
    rows, ok = [], True
    for sweep in args.sweeps:
        if not os.path.isdir(sweep):
            mmx_runs.fail(f"{sweep}: not a folder", mmx_runs.EXIT_USAGE)
        by_strategy = {}
        for run_dir in mmx_runs.find_run_dirs(sweep):
            s = mmx_runs.read_summary(run_dir)
            by_strategy.setdefault(s["strategy"], []).append((run_dir, s))
        if not by_strategy:
            mmx_runs.fail(f"{sweep}: no run folders", mmx_runs.EXIT_USAGE)
        for strategy in sorted(by_strategy):
            runs = by_strategy[strategy]
            complete = sum(1 for _, s in runs if s["complete"])
            crashed = [d for d, s in runs if s.get("crashed")]
            pinned = [d for d, s in runs
                      if s.get("pinned_seconds", 0.0) > args.pinned_share * s.get("sim_seconds", 0)]
            clear = [s.get("min_clearance", float("nan")) for _, s in runs]
            braked = [(d, s["emergency_stops"]) for d, s in runs if s.get("emergency_stops", 0) > 0]
            # The margin the planner planned with (0 for summaries without their config).
            too_close = [(d, s["min_clearance"]) for d, s in runs
                         if not s.get("min_clearance", float("nan"))
                         >= max(margin(s), sys.float_info.min)]
            pin_s = [s.get("pinned_seconds", 0.0) for _, s in runs]
            rows.append([os.path.basename(os.path.normpath(sweep)), strategy, str(len(runs)),
                         str(complete), str(len(crashed)), str(len(pinned)),
                         str(sum(s.get("recoveries", 0) for _, s in runs)),
                         str(sum(s.get("emergency_stops", 0) for _, s in runs)),
                         checked_stops([s for _, s in runs]),
                         str(sum(s.get("fallbacks", 0) for _, s in runs)),
                         f"{statistics.median(pin_s):.1f} / {max(pin_s):.1f}",
                         f"{max(s.get('longest_pinned_seconds', float('nan')) for _, s in runs):.1f}",
                         f"{min(clear):.3f} / {statistics.median(clear):.3f}",
                         f"{max(s.get('max_tracking_error', float('nan')) for _, s in runs):.3f}",
                         f"{statistics.median(s.get('global_moves', 0) for _, s in runs):.0f}",
                         f"{statistics.median(s['final']['surface_coverage'] for _, s in runs):.3f}",
                         clear_cells([s.get("surface_cells_clear_max") for _, s in runs])])
            for d in crashed:
                print(f"crashed: {d}", file=sys.stderr)
            for d in pinned:
                print(f"pinned: {d}", file=sys.stderr)
            for d, n in braked:
                print(f"emergency stops: {d} ({n})", file=sys.stderr)
            for d, c in too_close:
                print(f"min_clearance below the safety margin: {d} ({c} m)", file=sys.stderr)
            if (complete < len(runs) or crashed or pinned or too_close
                    or (braked and not args.allow_emergency_stops)):
                ok = False
    widths = [max(len(r[i]) for r in rows + [header]) for i in range(len(header))]
    for r in [header] + rows:
        print("  ".join(c.ljust(w) for c, w in zip(r, widths)))
    if args.markdown:
        with open(args.markdown, "w", encoding="utf-8") as f:
            f.write("| " + " | ".join(header) + " |\n")
            f.write("|" + "---|" * len(header) + "\n")
            for r in rows:
                f.write("| " + " | ".join(r) + " |\n")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
