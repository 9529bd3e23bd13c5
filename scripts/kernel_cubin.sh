#!/bin/bash
# Builds the solver kernel's file (cuda/dubins_kernel.cu) of a source tree into a cubin with the
# build's flags (sm_90, -O3, -fmad=false, -lineinfo; see cuda/CMakeLists.txt), prints ptxas's
# stack, spill and register figures of the three solver kernels, and the size and MD5 of each
# kernel's SASS (.text section). Why: a change meant to leave a kernel's code alone, or to make
# it smaller, can be checked here in about two minutes, with no device run; the same MD5 means
# the same machine code. Size per source line: scripts/sass_line_profile.py --size CUBIN NAME.
# usage: scripts/kernel_cubin.sh [SOURCE_ROOT] [OUT_DIR]   (defaults: this tree, /tmp/kernel_cubin)
#   EXTRA_FLAGS="-DGTO_PHASE_PROFILE" adds flags.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
root=$(cd "${1:-$here}" && pwd)
out=${2:-/tmp/kernel_cubin}
nvcc=${NVCC:-/usr/local/cuda/bin/nvcc}
mkdir -p "$out"
# shellcheck disable=SC2086
"$nvcc" -DGTO_HAVE_IPOPT=1 -I"$root" -I"$root/include" -isystem /usr/include/eigen3 -O3 -DNDEBUG \
  --generate-code=arch=compute_90,code=[sm_90] --expt-relaxed-constexpr -diag-suppress=20012 \
  -std=c++17 -fmad=false -lineinfo ${EXTRA_FLAGS:-} -Xptxas -v -cubin -x cu \
  "$root/cuda/dubins_kernel.cu" -o "$out/k.cubin" 2> "$out/ptxas.log"
python3 - "$out/k.cubin" "$out/ptxas.log" <<'PY'
import hashlib, re, subprocess, sys
cubin, log = sys.argv[1], open(sys.argv[2]).read()
name = lambda s: re.search(r"dubinsSolveKernelI(\w)Lb(\d)", s)
kind = lambda m: "%s %s" % ({"f": "float", "d": "double"}[m.group(1)], "shared-only" if m.group(2) == "1" else "generic")
props = {}
for m in re.finditer(r"Function properties for (\S+)\n\s+(.*)\n.*?Used (\d+) registers", log):
    k = name(m.group(1))
    if k:
        props[kind(k)] = "%s registers, %s" % (m.group(3), m.group(2).strip())
data = open(cubin, "rb").read()
out = subprocess.run(["readelf", "-S", "-W", cubin], capture_output=True, text=True).stdout
for line in out.splitlines():
    m = re.search(r"\]\s+(\.text\.\S+)\s+PROGBITS\s+\S+\s+([0-9a-f]+)\s+([0-9a-f]+)", line)
    k = name(m.group(1)) if m else None
    if k:
        off, size = int(m.group(2), 16), int(m.group(3), 16)
        print("%-18s %7d bytes  md5 %s  %s" % (kind(k), size, hashlib.md5(data[off:off + size]).hexdigest(),
                                              props.get(kind(k), "?")))
PY
