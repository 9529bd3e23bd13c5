#!/bin/bash
# Bundles the built tools, device_job.sh and a steps file into .gpu.tar.xz (about 20 MB) for
# the device tool: run it with carry [".gpu.tar.xz"] and the command
#   tar xJf .gpu.tar.xz && STEPS=$(basename STEPS_FILE) .gpu/device_job.sh BUDGET
# usage: scripts/device_bundle.sh STEPS_FILE [BUILD_DIR]   (/.gpu/ and /.gpu.tar.xz are to be
# in .git/info/exclude)
# EXTRA="SRC=NAME ..." adds more executables as .gpu/bin/NAME (another build of a tool, for an
# A/B in the same call; they load the same bundled libraries), and FILES="F ..." copies input
# files into .gpu/.
set -euo pipefail
steps=$1
build=${2:-build}
here=$(cd "$(dirname "$0")" && pwd)
rm -rf .gpu .gpu.tar.xz
../shared/gpu/bundle "$build" .gpu gto_tests bench_trajopt solve_edges forest_dubins bench_planners
cp "$here/device_job.sh" "$steps" .gpu/
for pair in ${EXTRA:-}; do
  src=${pair%%=*}
  name=${pair#*=}
  [ -x "$src" ] || { echo "device_bundle: no executable '$src'" >&2; exit 2; }
  cp "$src" ".gpu/bin/$name"
done
for f in ${FILES:-}; do cp "$f" .gpu/; done
tar cJf .gpu.tar.xz .gpu
ls -l .gpu.tar.xz
