#!/usr/bin/env python3
"""Warp instructions executed and stall samples per source line of one kernel, from Nsight
Compute's SASS source page and the line table of a cubin built here from the same source.

Why: `ncu --page source --print-source cuda` exports only the kernel's own .cu file, while most
of the solver kernel's instructions come from inlined headers (lu.h, dubins_block_solver.h).
The device machine has no nvdisasm; this machine's readelf decodes the cubin's .debug_line.

usage (static code size, no device run: SASS bytes per source line and file of one kernel):
  scripts/sass_line_profile.py --size kernel.cubin SECTION_SUBSTRING [TOP]
usage (size and MD5 of each matching kernel's SASS, with registers and stack from ptxas -v's log):
  scripts/sass_line_profile.py --md5 kernel.cubin SECTION_SUBSTRING [PTXAS_LOG]
usage (executed instructions):
  # on the device (see scripts/device_steps_session13.txt, step ncu):
  #   ncu ... --section SourceCounters -o rep APP && ncu -i rep.ncu-rep --page source --csv --print-source sass > sass.csv
  # here, the same kernel file with the build's flags and -cubin (see /tmp/exp/kp.sh in the notes):
  scripts/sass_line_profile.py sass.csv kernel.cubin SECTION_SUBSTRING [TOP]
COLUMN="L1 Wavefronts Shared Excessive" (any numeric column of the CSV) ranks the lines by that
column instead of executed instructions (e.g. shared-memory bank conflicts per line).
SECTION_SUBSTRING picks the kernel's .text section (e.g. dubinsSolveKernelIfLb1E); the cubin
must be the device's code: the script checks that the section's size equals the CSV's
instruction count times 16 bytes.
"""
import bisect
import collections
import csv
import hashlib
import os
import re
import subprocess
import sys


def sections(cubin):
    """The cubin's .text sections: (name, size, file offset), in order."""
    out = subprocess.run(["readelf", "-S", "-W", cubin], capture_output=True, text=True).stdout
    secs = []
    for line in out.splitlines():
        m = re.search(r"\]\s+(\.text\.\S+)\s+PROGBITS\s+\S+\s+([0-9a-f]+)\s+([0-9a-f]+)", line)
        if m:
            secs.append((m.group(1), int(m.group(3), 16), int(m.group(2), 16)))
    return secs


def line_sequences(cubin):
    """The .debug_line sequences: lists of (address, file, line), one a kernel, in order."""
    out = subprocess.run(["readelf", "--debug-dump=decodedline", cubin], capture_output=True, text=True).stdout
    seqs, cur, last, fname = [], [], -1, None
    for line in out.splitlines():
        if line.startswith("/") and line.rstrip().endswith(":"):
            fname = line.strip()[:-1]
            continue
        m = re.match(r"^(\S+)\s+(\d+)\s+(0x[0-9a-f]+|0)\s", line)
        if not m:
            continue
        a = int(m.group(3), 16)
        if a < last and a == 0:
            seqs.append(cur)
            cur = []
        cur.append((a, fname, int(m.group(2))))
        last = a
    seqs.append(cur)
    return seqs


def source_text(path, line):
    """Line `line` of file `path`, stripped ("" where it cannot be read)."""
    try:
        return open(path).read().splitlines()[line - 1].strip()
    except (OSError, IndexError):
        return ""


def kernel_sequence(cubin, want):
    """The .text section matching want, its size, and its line sequence sorted by address."""
    secs = sections(cubin)
    idx = [i for i, (name, _, _) in enumerate(secs) if want in name]
    if len(idx) != 1:
        sys.exit("need exactly one .text section matching %r, found %d" % (want, len(idx)))
    size = secs[idx[0]][1]
    # Sequences come in the order of the .text sections; pick the one whose extent fits.
    seqs = [s for s in line_sequences(cubin) if s]
    cands = [s for s in seqs if max(a for a, _, _ in s) < size and max(a for a, _, _ in s) >= size - 4096]
    if len(cands) != 1:
        sys.exit("cannot tell the kernel's line sequence apart (%d candidates)" % len(cands))
    return size, sorted(cands[0], key=lambda x: x[0])


def code_md5(cubin, want, ptxas_log):
    """Why: "the change leaves this kernel's code alone" is checked by comparing these MD5s
    of each matching kernel's SASS; ptxas -v's log (optional) adds its registers and stack."""
    props = {}
    if ptxas_log:
        log = open(ptxas_log).read()
        for m in re.finditer(r"Function properties for (\S+)\n\s+(.*)\n.*?Used (\d+) registers", log):
            props[m.group(1)] = "%s registers, %s" % (m.group(3), m.group(2).strip())
    data = open(cubin, "rb").read()
    for name, size, off in sections(cubin):
        if want in name:
            fn = name[len(".text."):]
            print("%7d bytes  md5 %s  %s  %s" % (size, hashlib.md5(data[off:off + size]).hexdigest(),
                                                 props.get(fn, ""), fn))


def code_size(cubin, want, top):
    """Why: the solver kernel waits on instruction fetch (ncu's no_instruction stall), so
    which inlined code takes the bytes matters; the line table tells it without a device."""
    size, seq = kernel_sequence(cubin, want)
    by_line, by_file = collections.Counter(), collections.Counter()
    for i, (a, f, l) in enumerate(seq):
        n = (seq[i + 1][0] if i + 1 < len(seq) else size) - a
        by_line[(f, l)] += n
        by_file[f] += n
    print("%d bytes of SASS (%d instructions)" % (size, size // 16))
    print("\n| file | bytes | share |\n|---|---:|---:|")
    for f, n in by_file.most_common():
        print("| %s | %d | %.1f%% |" % (f.split("/")[-1], n, 100.0 * n / size))
    print("\n| line | bytes | share | source |\n|---|---:|---:|---|")
    for (f, l), n in by_line.most_common(top):
        src = source_text(f, l)
        print("| %s:%d | %d | %.1f%% | `%s` |" % (f.split("/")[-1], l, n, 100.0 * n / size, src[:70]))


def main():
    if sys.argv[1] == "--md5":
        code_md5(sys.argv[2], sys.argv[3], sys.argv[4] if len(sys.argv) > 4 else None)
        return
    if sys.argv[1] == "--size":
        code_size(sys.argv[2], sys.argv[3], int(sys.argv[4]) if len(sys.argv) > 4 else 40)
        return
    csv_path, cubin, want = sys.argv[1], sys.argv[2], sys.argv[3]
    top = int(sys.argv[4]) if len(sys.argv) > 4 else 40
    rows = list(csv.reader(open(csv_path)))
    hdr = rows[1]
    data = [r for r in rows[2:] if len(r) > 2]
    iE = hdr.index(os.environ.get("COLUMN", "Instructions Executed"))
    iS = hdr.index("Warp Stall Sampling (All Samples)")
    size, seq = kernel_sequence(cubin, want)
    if size != 16 * len(data):
        sys.exit("section is %d bytes, the CSV has %d instructions: not the same code" % (size, len(data)))
    addrs = [a for a, _, _ in seq]
    base = int(data[0][0], 16)
    by_line, by_file, stalls = collections.Counter(), collections.Counter(), collections.Counter()
    total = total_s = 0
    for r in data:
        off = int(r[0], 16) - base
        n, s = int(float(r[iE].replace(",", "") or 0)), int(r[iS])
        i = bisect.bisect_right(addrs, off) - 1
        f, l = (seq[i][1], seq[i][2]) if i >= 0 else ("?", 0)
        by_line[(f, l)] += n
        by_file[f] += n
        stalls[(f, l)] += s
        total += n
        total_s += s
    print("%s: %d; stall samples: %d" % (hdr[iE], total, total_s))
    print("\n| file | instructions |\n|---|---:|")
    for f, n in by_file.most_common():
        print("| %s | %.2f%% |" % (f.split("/")[-1], 100.0 * n / total))
    print("\n| line | %s | stall samples | source |\n|---|---:|---:|---|" % hdr[iE])
    for (f, l), n in by_line.most_common(top):
        src = source_text(f, l)
        print("| %s:%d | %.2f%% | %.2f%% | `%s` |" % (f.split("/")[-1], l, 100.0 * n / total,
                                                    100.0 * stalls[(f, l)] / max(total_s, 1), src[:70]))


if __name__ == "__main__":
    main()
