#!/usr/bin/python3
"""Plots the seed's three figures from bench_trajopt JSON files (python3-matplotlib).

usage: scripts/plot_bench.py OUT_DIR FILE.json|FILE.txt [...]
(.txt: bench_trajopt's printed table, for runs whose JSON was not kept.)
Rows of all files are merged; a (figure, backend, N, batch) seen twice keeps the last.
Writes OUT_DIR/fig1_one_pair.png, fig2_ten_pairs.png, fig3_batch.png, and fig4_flop_rate.png
(the FLOP rates bench_trajopt reports: figure 2's rows against N, figure 3's against the batch).
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def printed_rows(path):
    """Rows of bench_trajopt's printed table (figure backend N batch median[s] per-edge[ms]
    edges/s it/start conv ...), for runs whose JSON was not kept; '#' lines are comments."""
    rows = []
    with open(path) as f:
        for line in f:
            w = line.split()
            if not w or w[0].startswith("#") or w[0] not in ("1", "2", "3"):
                continue
            rows.append({"figure": w[0], "backend": w[1], "intervals": int(w[2]), "batch": int(w[3]),
                         "median_s": float(w[4]), "per_edge_ms": float(w[5]), "edges_per_s": float(w[6]),
                         "iterations_per_start": float(w[7]), "converged_share": float(w[8])})
    return rows


def load(paths):
    rows, meta = {}, []
    for p in paths:
        if p.endswith(".txt"):
            found = printed_rows(p)
        else:
            with open(p) as f:
                j = json.load(f)
            meta.append(j)
            found = j.get("rows", [])
        for r in found:
            rows[(r["figure"], r["backend"], r["intervals"], r["batch"])] = r
    return list(rows.values()), meta


def series(rows, figure, key_x, key_y):
    out = {}
    for r in rows:
        if r["figure"] != figure:
            continue
        out.setdefault(r["backend"], []).append((r[key_x], r[key_y]))
    return {b: sorted(v) for b, v in out.items()}


def plot(rows, figure, key_x, key_y, xlabel, ylabel, title, path, scale_y=1.0):
    s = series(rows, figure, key_x, key_y)
    if not s:
        return False
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for backend, pts in sorted(s.items()):
        ax.plot([p[0] for p in pts], [p[1] * scale_y for p in pts], marker="o", label=backend)
    ax.set_xscale("log", base=2 if key_x == "intervals" else 10)
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return True


def plot_flops(rows, path, where):
    """Achieved FLOP rate (bench_trajopt's gflop_per_s): figure 2 against N, figure 3 against
    the batch size, side by side; rows without a count (Ipopt) are left out."""
    counted = [r for r in rows if r.get("gflop_per_s", -1) > 0]
    if not counted:
        return False
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4))
    for ax, figure, key_x, xlabel, base in ((axes[0], "2", "intervals", "intervals N (ten pairs)", 2),
                                            (axes[1], "3", "batch", "batch size (N = 200)", 10)):
        for backend, pts in sorted(series(counted, figure, key_x, "gflop_per_s").items()):
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=backend)
        ax.set_xscale("log", base=base)
        ax.set_yscale("log")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("GFLOP/s (counted FLOPs / call time)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.suptitle("Fig. 4: achieved FLOP rate (" + where + ")")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return True


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    out, paths = sys.argv[1], sys.argv[2:]
    rows, meta = load(paths)
    where = ", ".join(sorted({m.get("gpu") or m.get("cpu", "?") for m in meta}))
    made = [
        plot(rows, "1", "intervals", "median_s", "intervals N", "runtime [ms]", "Fig. 1: one pair (" + where + ")",
             out + "/fig1_one_pair.png", 1e3),
        plot(rows, "2", "intervals", "per_edge_ms", "intervals N", "runtime per edge [ms]",
             "Fig. 2: ten pairs, average", out + "/fig2_ten_pairs.png"),
        plot(rows, "3", "batch", "edges_per_s", "batch size", "edges / s", "Fig. 3: N = 200, throughput",
             out + "/fig3_batch.png"),
        plot_flops(rows, out + "/fig4_flop_rate.png", where),
    ]
    if not any(made):
        sys.exit("plot_bench.py: no rows in " + " ".join(paths))


if __name__ == "__main__":
    main()
