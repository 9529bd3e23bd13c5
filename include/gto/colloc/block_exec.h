/// @file
/// Block-level execution for the phased solvers: the CPU block runner of DESIGN.md
/// ("Kernels that CI can test without a GPU").
///
/// A phased algorithm is written against an Exec with four operations, each a phase
/// followed by a barrier:
///   forEach(count, f)          f(k) for k = 0..count-1; thread t takes k = t, t+T, ...
///   reduce(count, init, partial, item, comb)
///                              every thread folds its items into one partial; the partials
///                              are then folded by a fixed pairwise tree (foldPartials), so
///                              the result (returned to all) is the same on the GPU, where
///                              warp shuffles do the tree, and here, bit for bit up to FMA;
///                              partial: W scalars a warp of block-shared memory for the
///                              kernel's fold across warps (this runner keeps its own)
///   single(f)                  f once (thread 0) between two barriers, e.g. a write to
///                              shared state that other threads read in the previous phase
///   threads()                  T, the block size the reductions are ordered by
/// Control flow between phases depends only on reduction results, so it is uniform across
/// the block. The CUDA twin (cuda/block_exec_cuda.cuh) runs the same phases with
/// __syncthreads() between them.
#pragma once

#include <cstddef>
#include <vector>

#include "gto/config.h"
#include "gto/linalg/core.h"

/// GTO_PHASE_PROFILE (CMake option of the same name, the CUDA library only): every phase
/// takes its caller's source line as its site, and the CUDA runner charges each block's
/// clock cycles from one phase's end to the next's to that site (cuda/block_exec_cuda.cuh).
/// The solver's wrappers of reduce() pass their own callers' lines on. Off: no parameter.
#if defined(GTO_PHASE_PROFILE)
#define GTO_PHASE_SITE_PARAM , [[maybe_unused]] int site = __builtin_LINE()
#define GTO_PHASE_SITE_ARG , site
#else
#define GTO_PHASE_SITE_PARAM
#define GTO_PHASE_SITE_ARG
#endif

namespace gto {

/// Runs a block's phases on one CPU thread: phase k for threads 0..T-1, then phase k+1.
/// One object per CPU thread: reduce() writes the object's own buffer.
class CpuBlockExec {
 public:
  /// T = threads, the thread count the CUDA kernel launches the same algorithm with.
  /// reversed: threads run T-1 down to 0 within each phase (a test of the phases: a result
  /// that changes means one item read what another wrote in the same phase, a race on the
  /// GPU); reductions still fold the partials in thread order, so results must not change.
  explicit CpuBlockExec(int threads, bool reversed = false) : threads_(threads), reversed_(reversed) {}
  /// T.
  int threads() const { return threads_; }
  /// f(k) for every k < count, in the kernel's thread-major order.
  template <typename F>
  void forEach(int count, F&& f GTO_PHASE_SITE_PARAM) const {
    for (int i = 0; i < threads_; ++i) {
      const int t = reversed_ ? threads_ - 1 - i : i;
      for (int k = t; k < count; k += threads_) f(k);
    }
  }
  /// Fold of item(k) over k < count with comb(acc, v), ordered as in the kernel; count >= 1.
  /// The kernel's workspace (W scalars a warp, for its fold across warps) is not needed here:
  /// the per-thread partials go to this runner's own buffer, so that the block's workspace
  /// need not hold threads() * W scalars that only the CPU would use.
  template <typename T, int W, typename Item, typename Comb>
  Vector<T, W> reduce(int count, const Vector<T, W>& init, T* /*kernel workspace*/, Item&& item,
                      Comb&& comb GTO_PHASE_SITE_PARAM) const {
    const std::size_t bytes = std::size_t(threads_) * W * sizeof(T);
    if (scratch_.size() * sizeof(Chunk) < bytes) scratch_.resize(bytes / sizeof(Chunk) + 1);
    T* partial = reinterpret_cast<T*>(scratch_.data());
    for (int i = 0; i < threads_; ++i) {
      const int t = reversed_ ? threads_ - 1 - i : i;
      Vector<T, W> acc = init;
      for (int k = t; k < count; k += threads_) comb(acc, item(k));
      for (int c = 0; c < W; ++c) partial[t * W + c] = acc[c];
    }
    return foldPartials<T, W>(count < threads_ ? count : threads_, partial, comb);
  }
  /// f once.
  template <typename F>
  void single(F&& f GTO_PHASE_SITE_PARAM) const {
    f();
  }

  /// The fold of the partials both runners do: a pairwise tree, at stride s = 1, 2, 4, ...
  /// partial t (t a multiple of 2s) takes comb(partial t, partial t + s) where t + s < used;
  /// the result is partial 0. log2(T) combining steps instead of T - 1 in a chain: the GPU
  /// does each stride with one warp shuffle, with no barrier inside a warp. Only the first
  /// used = min(threads, count) partials hold items (at least 1); the others are init,
  /// which the solvers' folds leave unchanged, so skipping them is exact. Overwrites partial.
  template <typename T, int W, typename Comb>
  GTO_HD static Vector<T, W> foldPartials(int used, T* partial, Comb&& comb) {
    for (int s = 1; s < used; s *= 2) {
      for (int t = 0; t + s < used; t += 2 * s) {
        Vector<T, W> a, b;
        GTO_UNROLL
        for (int i = 0; i < W; ++i) {
          a[i] = partial[t * W + i];
          b[i] = partial[(t + s) * W + i];
        }
        comb(a, b);
        GTO_UNROLL
        for (int i = 0; i < W; ++i) partial[t * W + i] = a[i];
      }
    }
    Vector<T, W> res;
    GTO_UNROLL
    for (int i = 0; i < W; ++i) res[i] = partial[i];
    return res;
  }

 private:
  struct alignas(16) Chunk {
    unsigned char bytes[16];
  };
  int threads_;
  bool reversed_;
  mutable std::vector<Chunk> scratch_;  ///< the partials of reduce(), threads() * W scalars
};

}  // namespace gto
