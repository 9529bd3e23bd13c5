#!/usr/bin/python3
"""Plots median best cost vs time per planner for one forest of a bench_planners JSON file.

usage: scripts/plot_planners.py FILE.json OUT.png [--forest TAG_OR_INDEX] [--relative]

The curves are the "progress" medians bench_planners writes (the planners' own best cost,
sampled by ompl::tools::Benchmark every --update seconds; a median is drawn only where more
than half of the runs have a solution; the grid runs past the time limit, dashed, where a
run overran it). Time is on a log axis. --relative divides the costs
by the forest's best re-checked final cost. The legend gives each planner's solved share and
re-check failures. Needs python3-matplotlib (Debian).
"""
import argparse
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def pick_forest(doc, which):
    forests = doc.get("forests", [])
    if not forests:
        sys.exit("plot_planners.py: the file has no forests")
    if which is None:
        return forests[0]
    for f in forests:
        if f.get("forest") == which:
            return f
    try:
        return forests[int(which)]
    except (ValueError, IndexError):
        tags = ", ".join(str(f.get("forest")) for f in forests)
        sys.exit(f"plot_planners.py: no forest '{which}' (have: {tags}, or an index)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("json")
    ap.add_argument("png")
    ap.add_argument("--forest", help="forest tag (e.g. seed1) or index; default: the first")
    ap.add_argument("--relative", action="store_true", help="cost relative to the forest's best final cost")
    a = ap.parse_args()
    try:
        with open(a.json) as f:
            doc = json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"plot_planners.py: cannot read {a.json}: {e}")
    forest = pick_forest(doc, a.forest)
    best = forest.get("best_cost_m")
    if a.relative and not best:
        sys.exit("plot_planners.py: --relative needs a best cost, and this forest has no solution")

    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    drawn = 0
    for p in forest.get("planners", []):
        prog = p.get("progress", {})
        ts, cs = prog.get("t_s", []), prog.get("median_cost_m", [])
        pts = [(t, c / best if a.relative else c) for t, c in zip(ts, cs) if c is not None and t > 0]
        label = f"{p['name'].replace('geometric_', '').replace('control_', '')} " \
                f"({p['solved']}/{p['runs']} solved"
        label += f", {p['recheck_failures']} failed re-check)" if p.get("recheck_failures") else ")"
        if not pts:
            ax.plot([], [], label=label + ": no median solution")
            continue
        # Step plot: the best cost holds until the next sample.
        ax.step([t for t, _ in pts], [c for _, c in pts], where="post", label=label,
                marker="o" if len(pts) == 1 else None)  # a lone point: a solution only at the end
        drawn += 1
    ax.set_xscale("log")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("median cost / best final cost" if a.relative else "median best cost [m]")
    runs = max((p.get("runs", 0) for p in forest.get("planners", [])), default=0)
    ax.set_title(f"{forest.get('scenario', forest.get('forest'))}\n"
                 f"{runs} runs of {doc.get('time_s')} s, backend {doc.get('backend')}", fontsize=10)
    if doc.get("time_s"):
        ax.axvline(doc["time_s"], color="grey", lw=0.6, ls="--")  # the time limit; runs may overrun it
    if best and not a.relative:
        ax.axhline(best, color="grey", lw=0.6, ls=":")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.png, dpi=130)
    print(f"wrote {a.png} ({drawn} curves)")


if __name__ == "__main__":
    main()
