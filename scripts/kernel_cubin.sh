#!/bin/bash
# Builds the solver kernel's file (cuda/dubins_kernel.cu) of a source tree into a cubin with the
# build's flags (sm_90, -O3, -fmad=false, -lineinfo: keep them as cuda/CMakeLists.txt sets them),
# and prints, for each solver kernel, the size and MD5 of its SASS and ptxas's register, stack
# and spill figures (scripts/sass_line_profile.py --md5). Why: a change meant to leave a kernel's
# code alone, or to make it smaller, can be checked here in about 40 s, with no device run; the
# same MD5 means the same machine code. Size per source line: sass_line_profile.py --size.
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
python3 "$here/scripts/sass_line_profile.py" --md5 "$out/k.cubin" dubinsSolveKernel "$out/ptxas.log"
