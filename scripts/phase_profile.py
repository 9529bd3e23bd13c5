#!/usr/bin/env python3
"""The solver kernel's clock cycles per phase site, from a GTO_PHASE_PROFILE build's dump.

Why: Nsight Compute counts instructions and stalls, but the kernel is latency-bound, so what
decides its speed is how long each phase keeps a block between two barriers. A build with
-DGTO_PHASE_PROFILE=ON charges each block's SM clock cycles from one phase's end to the next
to the source line of the next phase (cuda/block_exec_cuda.cuh); this script names the sites
and sums them by the solver function they are in.

usage:
  GTO_PHASE_PROFILE_OUT=prof.txt solve_edges -b cuda ...   # built with -DGTO_PHASE_PROFILE=ON
  scripts/phase_profile.py prof.txt EDGES [SOLVER_HEADER [KERNEL_SOURCE]]
EDGES: the edges the run solved (for cycles an edge). The sources default to this checkout's;
they must be the profiled build's (the sites are line numbers).
"""
import collections
import os
import re
import sys

PHASE_CALL = re.compile(r"\b(forEach|reduce|single|maxOf|minOf)\b|\bsum<")
FUNC = re.compile(r"^  (?:template <[^>]*>\s*)?GTO_HD(?:_INLINE)? [^=;]*?\b(\w+)\(")


def enclosing_function(lines, i):
    for j in range(i, -1, -1):
        m = FUNC.match(lines[j])
        if m:
            return m.group(1)
    return "?"


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(here)
    dump, edges = sys.argv[1], int(sys.argv[2])
    header = sys.argv[3] if len(sys.argv) > 3 else os.path.join(root, "include/gto/colloc/dubins_block_solver.h")
    kernel = sys.argv[4] if len(sys.argv) > 4 else os.path.join(root, "cuda/dubins_kernel.cu")
    hl = open(header).read().split("\n")
    kl = open(kernel).read().split("\n")
    rows = []
    skipped = 0
    for line in open(dump):
        f = line.split()
        if len(f) != 3 or not all(v.isdigit() for v in f):
            skipped += 1  # not a dump line (another writer's text in the same file)
            continue
        site, cycles, phases = (int(v) for v in f)
        src, text, func = "?", "", "?"
        for name, lines in (("solver", hl), ("kernel", kl)):
            if 0 < site <= len(lines) and PHASE_CALL.search(lines[site - 1]):
                src, text, func = name, lines[site - 1].strip(), enclosing_function(lines, site - 1)
                break
        rows.append((site, cycles, phases, src, func, text))
    total = sum(r[1] for r in rows)
    if skipped:
        print(f"({skipped} lines not of the dump's form skipped)")
    print(f"{total / edges:,.0f} cycles an edge (a block's clock, summed over its phases), {edges} edges")
    print(f"{'line':>5} {'share':>6} {'cyc/edge':>9} {'phases/edge':>11} {'cyc/phase':>9}  function: code")
    for site, cycles, phases, src, func, text in sorted(rows, key=lambda r: -r[1]):
        print(f"{site:>5} {100 * cycles / total:5.1f}% {cycles / edges:9.0f} {phases / edges:11.2f} "
              f"{cycles / phases:9.0f}  {func}: {text[:70]}" + ("" if src == "solver" else f" [{src}]"))
    by = collections.defaultdict(lambda: [0, 0])
    for site, cycles, phases, src, func, text in rows:
        by[func][0] += cycles
        by[func][1] += phases
    print("\nby function:")
    for func, (cycles, phases) in sorted(by.items(), key=lambda kv: -kv[1][0]):
        print(f"  {func:<28} {100 * cycles / total:5.1f}% {cycles / edges:9.0f} cycles an edge, "
              f"{phases / edges:7.1f} phases an edge")


if __name__ == "__main__":
    main()
