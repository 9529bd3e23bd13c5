#!/usr/bin/env python3
"""Where a solver launch's time goes, and its FLOP rate two ways, from ncu text reports.

Each file is the output of one `ncu ... bench_trajopt --batch-sizes B --cuda-chunk-starts B`
step of scripts/device_steps_session23.txt: bench_trajopt's own FLOP census of the batch (the
"flops" line: the solver's arithmetic counted on the CPU) and ncu's report of the batch's one
launch (executed FP instructions, SpeedOfLight, Occupancy, Scheduler and Warp State sections,
shared-memory bank conflicts, stall reasons). Prints a markdown table, one column a file.
usage: scripts/ncu_flops_summary.py NAME=FILE ...
"""
import re
import sys


def metric(text, name):
    """The value of the first line that starts with name (commas dropped), or None."""
    m = re.search(r"^\s+" + re.escape(name) + r"\s+(?:\S+\s+)?([\d,.]+)\s*$", text, re.M)
    return float(m.group(1).replace(",", "")) if m else None


def summary(text):
    s = {}
    m = re.search(r"^flops .*?: ([\d.e+]+) FLOPs .* in (\d+) iterations", text, re.M)
    s["census"] = float(m.group(1)) if m else None
    s["iterations"] = int(m.group(2)) if m else None
    p = "smsp__sass_thread_inst_executed_op_"
    f32 = [metric(text, p + k + "_pred_on.sum") or 0.0 for k in ("fadd", "fmul", "ffma")]
    f64 = [metric(text, p + k + "_pred_on.sum") or 0.0 for k in ("dadd", "dmul", "dfma")]
    s["exec32"] = f32[0] + f32[1] + 2 * f32[2]
    s["exec64"] = f64[0] + f64[1] + 2 * f64[2]
    m = re.search(r"^\s+Duration\s+(us|ms|s)\s+([\d,.]+)\s*$", text, re.M)
    s["us"] = float(m.group(2).replace(",", "")) * {"us": 1.0, "ms": 1e3, "s": 1e6}[m.group(1)] if m else None
    s["theo"] = metric(text, "Theoretical Occupancy")
    s["ach"] = metric(text, "Achieved Occupancy")
    s["issue"] = metric(text, "Issued Warp Per Scheduler")
    s["cpi"] = metric(text, "Warp Cycles Per Issued Instruction")
    s["threads"] = metric(text, "Avg. Active Threads Per Warp")
    s["regs"] = metric(text, "Registers Per Thread")
    s["block"] = metric(text, "Block Size")
    s["limit"] = {k: metric(text, "Block Limit " + k) for k in ("Registers", "Shared Mem", "Warps")}
    s["sm"] = metric(text, "Compute (SM) Throughput")
    for op in ("ld", "st"):
        c = metric(text, "l1tex__data_bank_conflicts_pipe_lsu_mem_shared_op_%s.sum" % op)
        w = metric(text, "l1tex__data_pipe_lsu_wavefronts_mem_shared_op_%s.sum" % op)
        s["bank_" + op] = 100.0 * c / w if c is not None and w else None
    stalls = re.findall(r"smsp__average_warps_issue_stalled_(\w+?)_per_issue_active\.ratio\s+inst\s+([\d.]+)", text)
    s["stalls"] = sorted(((float(v), k) for k, v in stalls if k != "selected"), reverse=True)[:3]
    return s


def main():
    cols = []
    for arg in sys.argv[1:]:
        name, path = arg.rsplit("=", 1)
        with open(path) as f:
            cols.append((name, summary(f.read())))
    rows = [
        ("launch: block size, registers", lambda s: "%d threads, %d" % (s["block"], s["regs"])),
        ("duration [us]", lambda s: "%.1f" % s["us"]),
        ("counted FLOPs (census; iterations)", lambda s: "%.4g (%d)" % (s["census"], s["iterations"])),
        ("executed FP32 / FP64 FLOPs (ncu)", lambda s: "%.4g / %.3g" % (s["exec32"], s["exec64"])),
        ("executed / counted", lambda s: "%.3f" % ((s["exec32"] + s["exec64"]) / s["census"])),
        ("counted FLOP rate [TFLOP/s]", lambda s: "%.3f" % (s["census"] / s["us"] * 1e-6)),
        ("executed FLOP rate [TFLOP/s]", lambda s: "%.3f" % ((s["exec32"] + s["exec64"]) / s["us"] * 1e-6)),
        ("occupancy theoretical / achieved [%]", lambda s: "%.2f / %.2f" % (s["theo"], s["ach"])),
        ("block limit: registers / shared memory", lambda s: "%d / %d" % (s["limit"]["Registers"], s["limit"]["Shared Mem"])),
        ("issued warps per scheduler per cycle", lambda s: "%.2f" % s["issue"]),
        ("warp cycles per issued instruction", lambda s: "%.2f" % s["cpi"]),
        ("active threads per warp", lambda s: "%.1f" % s["threads"]),
        ("SM throughput [% of peak]", lambda s: "%.1f" % s["sm"]),
        ("shared bank conflicts, ld / st [% of wavefronts]", lambda s: "%.1f / %.1f" % (s["bank_ld"], s["bank_st"])),
        ("top stalls [cycles per issue]", lambda s: ", ".join("%s %.2f" % (k, v) for v, k in s["stalls"])),
    ]
    print("| | " + " | ".join(n for n, _ in cols) + " |")
    print("|---|" + "---|" * len(cols))
    for label, fmt in rows:
        cells = []
        for _, s in cols:
            try:
                cells.append(fmt(s))
            except (TypeError, KeyError, ZeroDivisionError):
                cells.append("n/a")
        print("| " + label + " | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
