// The dense clearance kernel: one block per trajectory, thread t on intervals t, t + 32, ...,
// env/clearance_batch.h's block check with CudaBlockExec (the CPU block runner runs the same).
#include "cuda/clearance_kernel.h"

#include "cuda/block_exec_cuda.cuh"
#include "cuda/cuda_check.h"

namespace gto::cuda {

namespace {

/// Min blocks 1 in the bounds: with the block size alone ptxas aims at 32 resident blocks
/// and keeps the grid search of forest_grid.h in 96 registers with a 112-byte stack frame of
/// spills; this way 128 registers, no local memory, 16 blocks per SM.
__global__ void __launch_bounds__(kClearanceThreads, 1) clearanceKernel(const env::PackedInterval* iv, const int* first,
                                                                     int count, const env::FlatForest forest,
                                                                     double maxStep, double* out) {
  __shared__ double partial[kClearanceThreads * env::kClearanceReduceWidth];
  const CudaBlockExec ex;
  for (int p = int(blockIdx.x); p < count; p += int(gridDim.x)) {
    const int b = first[p], e = first[p + 1];
    const Vector<double, env::kClearanceReduceWidth> r =
        env::blockTrajectoryClearance(ex, iv + b, e - b, forest, maxStep, partial);
    if (threadIdx.x == 0) {
      for (int i = 0; i < env::kClearanceReduceWidth; ++i) out[std::size_t(p) * env::kClearanceReduceWidth + i] = r[i];
    }
  }
}

}  // namespace

void launchClearanceKernel(const env::PackedInterval* iv, const int* first, int count, const env::FlatForest& forest,
                           double maxStep, double* out, cudaStream_t stream) {
  if (count <= 0) return;
  // One block per trajectory up to a grid that fills the device many times over; the
  // kernel strides beyond it.
  const int grid = count < 65535 ? count : 65535;
  clearanceKernel<<<grid, kClearanceThreads, 0, stream>>>(iv, first, count, forest, maxStep, out);
  GTO_CUDA_CHECK(cudaGetLastError());
}

}  // namespace gto::cuda
