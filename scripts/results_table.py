#!/usr/bin/python3
"""The per-strategy table of results/README.md: medians at the end of the runs of a sweep.

    scripts/results_table.py SWEEP_DIR

One Markdown row per strategy (mi, mi_mi, cmi_mi): runs, complete, crashed, then over the
complete, uncrashed runs the medians of summary.json `final` (spatial and thermal gain,
surface and thermal coverage, within 2 sigma, NEES), of the sources and people found (of
how many are labelled), the runs that found every person, the median `all_found_t` over the
runs that found every source, the median number of global moves and of wall seconds.
Exit 2 when the folder holds no summary.json.
"""
import glob
import json
import os
import statistics
import sys

STRATEGIES = ["mi", "mi_mi", "cmi_mi"]


def fmt_median(values, digits):
    return f"{statistics.median(values):.{digits}f}" if values else "–"


def row(strategy, summaries):
    done = [s for s in summaries if s.get("complete") and not s.get("crashed")]
    crashed = sum(1 for s in summaries if s.get("crashed"))

    def final(key):
        return [s["final"][key] for s in done if s["final"].get(key) is not None]

    sources = [len(s["sources"]) for s in done]
    people = [sum(1 for x in s["sources"] if x["kind"] == "person") for s in done]
    found = [sum(1 for x in s["sources"] if x["first_found_t"] is not None) for s in done]
    people_found = [
        sum(1 for x in s["sources"] if x["kind"] == "person" and x["first_found_t"] is not None)
        for s in done
    ]
    all_people = sum(1 for f, n in zip(people_found, people) if f == n and n > 0)
    all_found = [s["all_found_t"] for s in done if s.get("all_found_t") is not None]
    all_found_text = (
        f"{statistics.median(all_found):.0f} s ({len(all_found)} runs)" if all_found else "never"
    )
    n_sources = max(sources) if sources else 0
    n_people = max(people) if people else 0
    cells = [
        f"`{strategy}`",
        str(len(summaries)),
        str(len(done)),
        str(crashed),
        fmt_median(final("spatial_gain"), 0),
        fmt_median(final("thermal_gain"), 0),
        fmt_median(final("surface_coverage"), 3),
        fmt_median(final("thermal_coverage"), 3),
        f"{fmt_median(found, 1)} of {n_sources}",
        f"{fmt_median(people_found, 1)} of {n_people}",
        f"{all_people} of {len(done)}",
        all_found_text,
        fmt_median(final("thermal_within_2sigma"), 3),
        fmt_median(final("thermal_nees"), 0),
        fmt_median([s["global_moves"] for s in done], 0),
        fmt_median([s["wall_seconds"] for s in done], 1),
    ]
    return "| " + " | ".join(cells) + " |"


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    sweep = argv[0]
    by_strategy = {}
    for path in sorted(glob.glob(os.path.join(sweep, "**", "summary.json"), recursive=True)):
        with open(path, encoding="utf-8") as f:
            s = json.load(f)
        by_strategy.setdefault(s["strategy"], []).append(s)
    if not by_strategy:
        print(f"results_table.py: no summary.json below {sweep}", file=sys.stderr)
        return 2
    print(
        "| strategy | runs | complete | crashed | spatial gain | thermal gain | surface coverage "
        "| thermal coverage | found | people found | all people found | all found t (median) "
        "| within 2σ | NEES | global moves | wall s |"
    )
    print("| --- " * 16 + "|")
    for strategy in STRATEGIES + sorted(set(by_strategy) - set(STRATEGIES)):
        if strategy in by_strategy:
            print(row(strategy, by_strategy[strategy]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
