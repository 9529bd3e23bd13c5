/// @file
/// The CUDA twin of CpuBlockExec (colloc/block_exec.h): the same four operations, with
/// thread t = threadIdx.x of a block of blockDim.x threads and __syncthreads() after each
/// phase. Reductions fold per-thread partials in thread order, exactly as the CPU runner.
#pragma once

#include "gto/colloc/block_exec.h"
#include "gto/config.h"
#include "gto/linalg/core.h"

namespace gto {

/// Block-level phases on the GPU; every thread of the block must make the same calls.
/// Host-side bodies are empty: the type is only used in kernels (its methods are
/// __host__ __device__ so that host passes over the solver templates compile).
struct CudaBlockExec {
  /// blockDim.x.
  GTO_HD_INLINE int threads() const {
#if defined(__CUDA_ARCH__)
    return int(blockDim.x);
#else
    return 1;
#endif
  }
  /// f(k) for k = threadIdx.x, + blockDim.x, ... < count; then a barrier.
  template <typename F>
  GTO_HD_INLINE void forEach(int count, F&& f) const {
#if defined(__CUDA_ARCH__)
    for (int k = int(threadIdx.x); k < count; k += int(blockDim.x)) f(k);
    __syncthreads();
#else
    (void)count;
    (void)f;
#endif
  }
  /// The block-wide fold of item(k), ordered as CpuBlockExec::reduce; result on every thread.
  template <typename T, int W, typename Item, typename Comb>
  GTO_HD_INLINE Vector<T, W> reduce(int count, const Vector<T, W>& init, T* partial, Item&& item,
                                    Comb&& comb) const {
#if defined(__CUDA_ARCH__)
    Vector<T, W> acc = init;
    for (int k = int(threadIdx.x); k < count; k += int(blockDim.x)) comb(acc, item(k));
    GTO_UNROLL
    for (int i = 0; i < W; ++i) partial[threadIdx.x * W + i] = acc[i];
    __syncthreads();
    const int used = count < int(blockDim.x) ? count : int(blockDim.x);
    const Vector<T, W> res = CpuBlockExec::foldPartials<T, W>(used, partial, comb);
    __syncthreads();  // partial is reused by the next reduction
    return res;
#else
    (void)count;
    (void)partial;
    (void)item;
    (void)comb;
    return init;
#endif
  }
  /// f on thread 0, between two barriers: f may overwrite what the other threads read
  /// since the last phase (found by racecheck: the line-search filter, shifted when full).
  template <typename F>
  GTO_HD_INLINE void single(F&& f) const {
#if defined(__CUDA_ARCH__)
    __syncthreads();
    if (threadIdx.x == 0) f();
    __syncthreads();
#else
    (void)f;
#endif
  }
};

}  // namespace gto
