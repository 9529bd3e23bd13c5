#!/bin/bash
# Bundles the built tools, device_job.sh and a steps file into .gpu.tar.xz (about 20 MB) for
# the device tool: run it with carry [".gpu.tar.xz"] and the command
#   tar xJf .gpu.tar.xz && STEPS=$(basename STEPS_FILE) .gpu/device_job.sh BUDGET
# usage: scripts/device_bundle.sh STEPS_FILE [BUILD_DIR]   (/.gpu/ and /.gpu.tar.xz are to be
# in .git/info/exclude)
set -euo pipefail
steps=$1
build=${2:-build}
here=$(cd "$(dirname "$0")" && pwd)
rm -rf .gpu .gpu.tar.xz
../shared/gpu/bundle "$build" .gpu gto_tests bench_trajopt solve_edges forest_dubins bench_planners
cp "$here/device_job.sh" "$steps" .gpu/
tar cJf .gpu.tar.xz .gpu
ls -l .gpu.tar.xz
