#!/usr/bin/env bash
# Installs what is missing, builds everything and runs the whole test suite through ctest,
# then builds the CPU parts again with AddressSanitizer + UBSan (CUDA off) and runs their tests.
# GPU tests skip cleanly on a machine without a GPU.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
jobs=$(nproc)
"$root/scripts/install-deps.sh"

echo "== main build (Release, warnings as errors)"
cmake -S "$root" -B "$root/build" -DGTO_WERROR=ON
cmake --build "$root/build" -j"$jobs"
ctest --test-dir "$root/build" --output-on-failure -j"$jobs"

# The phase-profile build (cuda/CMakeLists.txt, GTO_PHASE_PROFILE) adds code to the kernel that
# no other build compiles: build its library here so that it keeps compiling without warnings.
# (Only where the main build had nvcc: it then made the CUDA library.)
if [ -f "$root/build/cuda/libgputrajopt_cuda.a" ]; then
  echo "== phase-profile build of the CUDA library (compile only)"
  cmake -S "$root" -B "$root/build-prof" -DGTO_CUDA=ON -DGTO_PHASE_PROFILE=ON -DGTO_WERROR=ON \
        -DGTO_BUILD_TESTS=OFF -DGTO_BUILD_DEMOS=OFF
  cmake --build "$root/build-prof" -j"$jobs" --target gputrajopt_cuda
fi

echo "== sanitizer build (ASan + UBSan, CPU parts only)"
cmake -S "$root" -B "$root/build-asan" -DGTO_CUDA=OFF -DGTO_SANITIZE=ON -DGTO_WERROR=ON \
      -DGTO_BUILD_DEMOS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build "$root/build-asan" -j"$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir "$root/build-asan" --output-on-failure -j"$jobs"
echo "== all tests passed"
