#!/usr/bin/env python3
"""Summary table (markdown) of a bench_matreduce JSON file: one row per size with the empty
kernel, the copy, the best tree kernel, the one-pass kernels and the CPU, plus registers and
local memory per kernel. Usage: matreduce_table.py RESULT.json"""
import json
import sys


def main(path):
    d = json.load(open(path))
    dv = d['device']
    print(f"{dv['name']} (sm_{dv['cc'].replace('.', '')}, {dv['sms']} SMs) — {d['date']} — `{d['command']}`; {d['reps']} calls (+{d['warmup']} warm-up)\n")
    print("| n | empty µs | copy GB/s (r+w) | best tree µs | onepass µs | onepass GB/s | % of copy | eigen µs | cpu µs |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for s in sorted(d["sizes"], key=lambda s: s["n"]):
        k = {r["name"]: r for r in s["kernels"]}
        trees = [r for n, r in k.items() if n.startswith(("static", "dynamic"))]
        best = min(trees, key=lambda r: r["mean_us"]) if trees else None
        op, eg, cpu = k.get("onepass"), k.get("eigen"), k.get("cpu")
        pct = 100.0 * op["gbps"] / s["copy"]["gbps"] if op else float("nan")
        n = s["n"]
        label = f"2^{n.bit_length() - 1}" if n & (n - 1) == 0 else str(n)
        fmt = lambda r, key="mean_us", f="{:.2f}": f.format(r[key]) if r else "-"
        print(f"| {label} | {s['empty']['mean_us']:.2f} | {s['copy']['gbps']:.0f} | "
              f"{fmt(best)} ({best['name'] if best else '-'}) | {fmt(op)} | {fmt(op, 'gbps', '{:.0f}')} | "
              f"{pct:.0f}% | {fmt(eg)} | {fmt(cpu)} |")
    res = d.get("resources")
    if res:
        print("\n| kernel | registers | local bytes |\n|---|---:|---:|")
        for r in res:
            print(f"| {r.get('name')} | {r.get('registers', r.get('regs'))} | {r.get('local_bytes', r.get('local'))} |")


if __name__ == "__main__":
    main(sys.argv[1])
