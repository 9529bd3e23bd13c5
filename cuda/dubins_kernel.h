/// @file
/// The Dubins solver kernel's launch interface (internal to cuda/): one thread block per
/// start, the phased solver of colloc/dubins_block_solver.h run by CudaBlockExec.
#pragma once

#include <cuda_runtime_api.h>

#include <cstddef>

#include "gto/colloc/dubins_block_solver.h"
#include "gto/colloc/dubins_edge_parts.h"

namespace gto::cuda {

/// One start as the kernel reads it (normalized units).
template <typename T>
struct DubinsKernelProblem {
  EdgeStartHead<T> head;       ///< poses, bound, initial h and barrier
  bool warm;                   ///< knots sampled on the device from warmPath (else the host's, in wIn)
  DubinsWarmPath<T> warmPath;  ///< the analytic warm start, where warm
};

/// Arguments of one launch; device pointers.
template <typename T>
struct DubinsKernelArgs {
  int n = 0;                                   ///< intervals
  int count = 0;                               ///< problems (starts) in this launch
  CostKind cost = CostKind::kPathLength;       ///< objective
  DubinsBlockOptions<T> opt;                   ///< stopping rules
  const T* scale = nullptr;                    ///< n interval scales or null
  const DubinsKernelProblem<T>* problems = nullptr;  ///< count problems
  const Vector<T, 4>* wIn = nullptr;           ///< count * (n + 1) initial knots
  Vector<T, 4>* wOut = nullptr;                ///< count * (n + 1) final knots
  DubinsBlockResult<T>* results = nullptr;     ///< count results
  unsigned char* globalWork = nullptr;         ///< null: workspace in shared memory
  std::size_t slotBytes = 0;                   ///< workspace bytes per block
};

/// What a launch reports as each problem ends, beyond a.wOut and a.results (a kernel argument
/// of its own: three more fields in DubinsKernelArgs took double's kernel, at 254 registers,
/// into a 64-byte stack frame).
struct DubinsKernelReport {
  DubinsDefectMax* defects = nullptr;  ///< a.count defect maxima (dubinsLaneDefects), or null: not computed
  /// Per problem, set to epoch once its knots, result and defects are written (and visible to
  /// the host, where they are mapped host memory), or null: no flags.
  unsigned long long* done = nullptr;
  unsigned long long epoch = 0;  ///< the value done[p] gets
};

/// How a launch for (T, n, filterCap) is shaped on the current device.
struct DubinsKernelShape {
  int threads = 0;              ///< threads per block
  std::size_t workBytes = 0;    ///< workspace bytes per block
  bool shared = false;          ///< workspace in dynamic shared memory (else global)
  int blocksPerSm = 0;          ///< resident blocks per SM for this shape
  int registers = 0;            ///< registers per thread of the kernel
  std::size_t localBytes = 0;   ///< local memory (stack, spills) per thread
};

/// The shape of launches for n intervals on the current device (sets the kernel's shared
/// memory attribute when the workspace fits); threads = 0: dubinsBlockThreads(n);
/// globalWork: the workspace in global memory even where it fits in shared memory.
template <typename T>
DubinsKernelShape dubinsKernelShape(int n, int filterCap, int threads = 0, bool globalWork = false);

/// Samples the knots of a.count problems' warm starts into wIn (a.wIn, writable) from their
/// warm paths, a thread a knot; frac: the n + 1 knot fractions (edgeKnotFractions). Problems
/// that are not warm keep the host's knots.
template <typename T>
void launchDubinsWarmKnots(const DubinsKernelArgs<T>& a, const T* frac, Vector<T, 4>* wIn, cudaStream_t stream);

/// Launches the kernel for a.count problems on stream with shape (the kernel's shared-memory
/// limit set to the shape's; grid chosen here:
/// one block per problem with shared workspace, resident blocks otherwise). Each block ends a
/// problem by writing its knots and result, its defects in double (report.defects), then its
/// flag (report.done): with the outputs in mapped host memory, each problem reaches the host
/// as it ends, and the host unpacks the edges that are done while the others still run.
template <typename T>
void launchDubinsKernel(const DubinsKernelArgs<T>& a, const DubinsKernelShape& shape, cudaStream_t stream,
                        const DubinsKernelReport& report = DubinsKernelReport());

}  // namespace gto::cuda
