/// @file
/// The CUDA twin of CpuBlockExec (colloc/block_exec.h): the same four operations, with
/// thread t = threadIdx.x of a block of blockDim.x threads and __syncthreads() after each
/// phase. Reductions fold per-thread partials by the CPU runner's pairwise tree
/// (CpuBlockExec::foldPartials), with warp shuffles: the same result, bit for bit.
#pragma once

#include "gto/colloc/block_exec.h"
#include "gto/config.h"
#include "gto/linalg/core.h"

namespace gto {

#if defined(GTO_PHASE_PROFILE)
/// Sites (source lines) the phase profile tells apart; a line past the last is charged to it.
constexpr int kPhaseProfileSites = 2048;
/// The phase profile of every block since the program started: clock cycles charged to each
/// site, and the phases that ended there. One copy a translation unit (no -rdc).
struct PhaseProfile {
  unsigned long long cycles[kPhaseProfileSites];  ///< summed over blocks
  unsigned long long phases[kPhaseProfileSites];  ///< phases ended at the site
};
/// The counters, zero at module load.
__device__ PhaseProfile gtoPhaseProfile;
#endif

/// Block-level phases on the GPU; every thread of the block must make the same calls.
/// Host-side bodies are empty: the type is only used in kernels (its methods are
/// __host__ __device__ so that host passes over the solver templates compile).
struct CudaBlockExec {
#if defined(GTO_PHASE_PROFILE)
  /// Starts the block's clock: the first phase is charged from here.
  GTO_HD_INLINE CudaBlockExec() { last_ = now(); }
  /// The SM's clock (0 on the host).
  GTO_HD_INLINE static long long now() {
#if defined(__CUDA_ARCH__)
    return clock64();
#else
    return 0;
#endif
  }
  /// Thread 0 charges the cycles since the last phase ended (its barrier) to site.
  GTO_HD_INLINE void charge(int site) const {
#if defined(__CUDA_ARCH__)
    if (threadIdx.x == 0) {
      const long long t = clock64();
      const int s = site < kPhaseProfileSites ? site : kPhaseProfileSites - 1;
      atomicAdd(&gtoPhaseProfile.cycles[s], static_cast<unsigned long long>(t - last_));
      atomicAdd(&gtoPhaseProfile.phases[s], 1ull);
      last_ = t;
    }
#else
    (void)site;
#endif
  }
  mutable long long last_;  ///< thread 0's clock at the last phase's end
#endif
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
  GTO_HD_INLINE void forEach(int count, F&& f GTO_PHASE_SITE_PARAM) const {
#if defined(__CUDA_ARCH__)
    for (int k = int(threadIdx.x); k < count; k += int(blockDim.x)) f(k);
    __syncthreads();
#if defined(GTO_PHASE_PROFILE)
    charge(site);
#endif
#else
    (void)count;
    (void)f;
#endif
  }
  /// The block-wide fold of item(k), ordered as CpuBlockExec::reduce; result on every thread.
  /// The tree's strides below 32 pair lanes of one warp (shuffles); the larger ones pair
  /// warps, whose results go through partial (one scalar group a warp) and are folded by
  /// every warp with the same shuffles. One warp: no shared memory, one barrier (the
  /// items may have written what the next phase reads).
  template <typename T, int W, typename Item, typename Comb>
  GTO_HD_INLINE Vector<T, W> reduce(int count, const Vector<T, W>& init, T* partial, Item&& item,
                                    Comb&& comb GTO_PHASE_SITE_PARAM) const {
#if defined(__CUDA_ARCH__)
    const int t = int(threadIdx.x), threads = int(blockDim.x);
    Vector<T, W> acc = init;
    for (int k = t; k < count; k += threads) comb(acc, item(k));
    const int used = count < threads ? count : threads;
    const int lane = t & 31, warp = t >> 5;
    const int inWarp = threads - 32 * warp < 32 ? threads - 32 * warp : 32;
    const unsigned mask = inWarp == 32 ? 0xffffffffu : (1u << inWarp) - 1u;
    warpTree<T, W>(acc, mask, lane, used - 32 * warp, comb);  // lane 0: this warp's fold
    if (threads > 32) {
      if (lane == 0) {
        GTO_UNROLL
        for (int i = 0; i < W; ++i) partial[warp * W + i] = acc[i];
      }
      __syncthreads();
      const int warpsUsed = (used + 31) / 32;
      if (lane < warpsUsed) {
        GTO_UNROLL
        for (int i = 0; i < W; ++i) acc[i] = partial[lane * W + i];
      }
      warpTree<T, W>(acc, mask, lane, warpsUsed, comb);
    }
    GTO_UNROLL
    for (int i = 0; i < W; ++i) acc[i] = __shfl_sync(mask, acc[i], 0);
    __syncthreads();  // the next phase may read what the items wrote, or reuse partial
#if defined(GTO_PHASE_PROFILE)
    charge(site);
#endif
    return acc;
#else
    (void)count;
    (void)partial;
    (void)item;
    (void)comb;
    return init;
#endif
  }
  /// The pairwise tree of foldPartials over lanes 0 .. used - 1 of one warp (used may exceed
  /// 32 or be below 1: only pairs inside [0, used) combine); lane 0 ends with the fold.
  template <typename T, int W, typename Comb>
  GTO_HD_INLINE static void warpTree(Vector<T, W>& acc, unsigned mask, int lane, int used, Comb&& comb) {
#if defined(__CUDA_ARCH__)
    // A loop, not unrolled: the solver inlines some twenty reductions, and unrolled trees
    // cost registers (the double kernel spilled more) for no fewer dependent steps.
#pragma unroll 1
    for (int s = 1; s < 32; s *= 2) {
      Vector<T, W> o;
      GTO_UNROLL
      for (int i = 0; i < W; ++i) o[i] = __shfl_down_sync(mask, acc[i], s);
      if ((lane & (2 * s - 1)) == 0 && lane + s < used) comb(acc, o);
    }
#else
    (void)acc;
    (void)mask;
    (void)lane;
    (void)used;
    (void)comb;
#endif
  }

  /// f on thread 0, between two barriers: f may overwrite what the other threads read
  /// since the last phase (found by racecheck: the line-search filter, shifted when full).
  template <typename F>
  GTO_HD_INLINE void single(F&& f GTO_PHASE_SITE_PARAM) const {
#if defined(__CUDA_ARCH__)
    __syncthreads();
    if (threadIdx.x == 0) f();
    __syncthreads();
#if defined(GTO_PHASE_PROFILE)
    charge(site);
#endif
#else
    (void)f;
#endif
  }
};

}  // namespace gto
