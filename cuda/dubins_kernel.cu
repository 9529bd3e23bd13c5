// The Dubins solver kernel: one block per start, thread j on interval j (and j + T, ...),
// the algorithm of colloc/dubins_block_solver.h phase for phase. Instantiated for float and
// double here only.
#include "cuda/dubins_kernel.h"

#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <type_traits>

#include "cuda/block_exec_cuda.cuh"
#include "cuda/cuda_check.h"

namespace gto::cuda {

namespace {

/// The defect maxima of a solution (knots w, interval length h, scales or null), on thread 0;
/// thread t takes intervals t, t + blockDim.x, ... (dubinsLaneDefects), a warp's lanes meet
/// by shuffles and the warps' maxima in scratch (one entry a warp that has intervals; a
/// maximum is the same in any order, so this is the host's walk along the knots).
/// blockDim.x is a multiple of 32. Ends with the block's threads apart: the caller syncs.
template <typename T>
__device__ __noinline__ DubinsDefectMax blockDefects(const Vector<T, 4>* w, int n, T h, const T* scale, DubinsDefectMax* scratch) {
  const int t = int(threadIdx.x), lane = t & 31, warp = t >> 5;
  DubinsDefectMax d = dubinsLaneDefects(w, n, h, scale, t, int(blockDim.x));
  for (int o = 16; o > 0; o /= 2) {
    DubinsDefectMax other;
    other.position = __shfl_xor_sync(0xffffffffu, d.position, o);
    other.heading = __shfl_xor_sync(0xffffffffu, d.heading, o);
    d = dubinsDefectMerge(d, other);
  }
  // Warps whose lanes have no interval hold zeros, the maxima's start: left out.
  const int warps = (min(int(blockDim.x), n) + 31) / 32;
  if (warps > 1) {
    if (lane == 0 && warp < warps) scratch[warp] = d;
    __syncthreads();
    if (t == 0)
      for (int k = 1; k < warps; ++k) d = dubinsDefectMerge(d, scratch[k]);
  }
  return d;
}

/// At most 256 threads (dubinsBlockThreads' cap) and one block per SM at least: lets ptxas
/// budget 255 registers a thread (with only the first bound it capped float at 128 and
/// spilled). No instantiation has a stack frame, and the resources ctest keeps it so.
/// kSharedOnly: the workspace is in shared memory, and the pointers say so. Where the
/// workspace may be in either (a runtime choice), every access is a generic one through a
/// 64-bit pointer; with shared memory only, the accesses are shared-memory ones with 32-bit
/// addresses, and ptxas gives float 216 registers instead of 254 (sm_90). On an H200 that
/// kernel ran N = 32 at 1.4x the rate (71 against 101 ms for 10^5 edges in one launch), with
/// the same 8 blocks per SM: from 169 registers up, two warps share a scheduler's registers.
/// Bounded for 12 one-warp blocks, __launch_bounds__(32, 12), it fits in 162 registers with no
/// stack frame and 9 blocks share an SM at N = 32, but it ran 1.48x slower (105 ms; 768e852).
/// Double keeps the generic kernel: addressing shared memory only, ptxas gives it a 16-byte
/// stack frame at 255 registers (global memory only, 104 bytes).
template <typename T, bool kSharedOnly>
__global__ void __launch_bounds__(256, 1) dubinsSolveKernel(const DubinsKernelArgs<T> a, const DubinsKernelReport r) {
  extern __shared__ __align__(16) unsigned char smem[];
  unsigned char* base = smem;
  if constexpr (!kSharedOnly) {
    if (a.globalWork != nullptr) base = a.globalWork + blockIdx.x * a.slotBytes;
  }
  DubinsBlockWork<T> wk;
  DubinsBlockWork<T>::layout(base, a.n, int(blockDim.x), a.opt.filterCap, &wk);
  const CudaBlockExec ex;
  const int n = a.n;
  for (int p = int(blockIdx.x); p < a.count; p += int(gridDim.x)) {
    const Vector<T, 4>* win = a.wIn + std::size_t(p) * (n + 1);
    ex.forEach(n + 1, [&](int k) { wk.w[k] = win[k]; });
    const EdgeStartHead<T>& head = a.problems[p].head;
    DubinsBlockProblem<T> prob;
    prob.n = n;
    prob.start = head.start;
    prob.goal = head.goal;
    prob.hMin = head.hMin;
    prob.cost = a.cost;
    prob.scale = a.scale;
    prob.mu0 = head.mu0;
    prob.centralStart = head.centralStart;
    DubinsBlockSolver<T, CudaBlockExec> solver(ex, prob, a.opt, wk);
    const DubinsBlockResult<T> res = solver.solve(head.h0);
    Vector<T, 4>* wout = a.wOut + std::size_t(p) * (n + 1);
    ex.forEach(n + 1, [&](int k) { wout[k] = wk.w[k]; });
    if (r.defects != nullptr) {
      // dw is dead once the solve is over: the warps' maxima meet there.
      const DubinsDefectMax d = blockDefects(wk.w, n, res.h, a.scale, reinterpret_cast<DubinsDefectMax*>(wk.dw));
      if (threadIdx.x == 0) r.defects[p] = d;
    }
    if (threadIdx.x == 0) a.results[p] = res;
    if (r.done != nullptr) {
      // Each thread's writes reach the host before the barrier; the flag after it.
      __threadfence_system();
      __syncthreads();
      if (threadIdx.x == 0) *reinterpret_cast<volatile unsigned long long*>(r.done + p) = r.epoch;
    }
    __syncthreads();  // the next problem overwrites wk.w (and dw), which the defects read
  }
}

/// Knot k of problem p's warm start, thread p (n + 1) + k (see launchDubinsWarmKnots).
template <typename T>
__global__ void dubinsWarmKnotsKernel(const DubinsKernelArgs<T> a, const T* frac, Vector<T, 4>* wIn) {
  const std::size_t knots = std::size_t(a.n) + 1;
  const std::size_t t = std::size_t(blockIdx.x) * blockDim.x + threadIdx.x;
  const std::size_t p = t / knots;
  if (p >= std::size_t(a.count)) return;
  const DubinsKernelProblem<T>& pr = a.problems[p];
  if (!pr.warm) return;
  const int k = int(t - p * knots);
  const DubinsWarmSampler<T> sampler(pr.warmPath);
  wIn[t] = dubinsWarmStartKnot(sampler, k, a.n, frac, pr.head.start, pr.head.goal);
}

/// Threads a block of the warm knots' kernel.
constexpr int kSmallKernelThreads = 128;

/// The kernel a launch of T runs: float's shared-only one where the workspace is in shared
/// memory, else the one that takes either (see dubinsSolveKernel).
template <typename T>
auto kernelFor(bool shared) {
  if constexpr (std::is_same<T, float>::value)
    return shared ? dubinsSolveKernel<T, true> : dubinsSolveKernel<T, false>;
  else
    return dubinsSolveKernel<T, false>;
}

/// Guards the kernels' shared-memory limits from being set between another thread's setting
/// and its use (the occupancy query, the launch).
std::mutex smemLimitMutex;

/// The kernel's shared-memory limit and carveout for a shape (call under smemLimitMutex).
/// With the workspace in global memory the carveout asks for the most L1 cache, which holds
/// the workspace; with it in shared memory the driver picks (it must fit the blocks).
template <typename T>
void setKernelMemoryFor(const DubinsKernelShape& s) {
  const auto kernel = kernelFor<T>(s.shared);
  if (s.shared)
    GTO_CUDA_CHECK(
        cudaFuncSetAttribute(kernel, cudaFuncAttributeMaxDynamicSharedMemorySize, int(s.workBytes)));
  GTO_CUDA_CHECK(cudaFuncSetAttribute(kernel, cudaFuncAttributePreferredSharedMemoryCarveout,
                                      s.shared ? int(cudaSharedmemCarveoutDefault) : int(cudaSharedmemCarveoutMaxL1)));
}

#if defined(GTO_PHASE_PROFILE)
/// The phase profile so far (every launch's blocks, since the program started) into the file
/// GTO_PHASE_PROFILE_OUT names, rewritten after each launch: "site cycles phases" a line, for
/// scripts/phase_profile.py. The launch is waited for, so a profiled run is no timing run.
void writePhaseProfile(cudaStream_t stream) {
  const char* path = std::getenv("GTO_PHASE_PROFILE_OUT");
  if (path == nullptr) return;
  GTO_CUDA_CHECK(cudaStreamSynchronize(stream));
  static PhaseProfile prof;
  GTO_CUDA_CHECK(cudaMemcpyFromSymbol(&prof, gtoPhaseProfile, sizeof(prof)));
  std::FILE* f = std::fopen(path, "w");
  if (f == nullptr) return;
  for (int s = 0; s < kPhaseProfileSites; ++s)
    if (prof.phases[s] != 0) std::fprintf(f, "%d %llu %llu\n", s, prof.cycles[s], prof.phases[s]);
  std::fclose(f);
}
#endif

}  // namespace

template <typename T>
DubinsKernelShape dubinsKernelShape(int n, int filterCap, int threads, bool globalWork) {
  DubinsKernelShape s;
  s.threads = threads > 0 ? threads : dubinsBlockThreads(n);
  s.workBytes = DubinsBlockWork<T>::layout(nullptr, n, s.threads, filterCap, nullptr);
  int dev = 0, optin = 0;
  GTO_CUDA_CHECK(cudaGetDevice(&dev));
  GTO_CUDA_CHECK(cudaDeviceGetAttribute(&optin, cudaDevAttrMaxSharedMemoryPerBlockOptin, dev));
  // No instantiation has static shared memory: whether the workspace fits is the same for all.
  s.shared = !globalWork && s.workBytes <= std::size_t(optin);
  cudaFuncAttributes attr;
  GTO_CUDA_CHECK(cudaFuncGetAttributes(&attr, kernelFor<T>(s.shared)));
  s.registers = attr.numRegs;
  s.localBytes = attr.localSizeBytes;
  const std::size_t dyn = s.shared ? s.workBytes : 0;
  const std::lock_guard<std::mutex> turn(smemLimitMutex);  // the query below reads the limits
  setKernelMemoryFor<T>(s);
  GTO_CUDA_CHECK(
      cudaOccupancyMaxActiveBlocksPerMultiprocessor(&s.blocksPerSm, kernelFor<T>(s.shared), s.threads, dyn));
  return s;
}

template <typename T>
void launchDubinsKernel(const DubinsKernelArgs<T>& a, const DubinsKernelShape& shape, cudaStream_t stream,
                        const DubinsKernelReport& report) {
  if (a.count <= 0) return;
  int grid = a.count;
  if (!shape.shared) {
    int dev = 0, sms = 0;
    GTO_CUDA_CHECK(cudaGetDevice(&dev));
    GTO_CUDA_CHECK(cudaDeviceGetAttribute(&sms, cudaDevAttrMultiProcessorCount, dev));
    const int resident = sms * (shape.blocksPerSm > 0 ? shape.blocksPerSm : 1);
    grid = a.count < resident ? a.count : resident;
  }
  // The shared-memory limit is the kernel's, not this shape's: another shape (another
  // CudaBackend, or kernelInfo() for another N) may have set it lower since, or may set it
  // from another thread between the two calls below (the lock is held while the launch is
  // queued, not while it runs).
  const std::lock_guard<std::mutex> turn(smemLimitMutex);
  setKernelMemoryFor<T>(shape);
  kernelFor<T>(shape.shared)<<<grid, shape.threads, shape.shared ? shape.workBytes : 0, stream>>>(a, report);
  GTO_CUDA_CHECK(cudaGetLastError());
#if defined(GTO_PHASE_PROFILE)
  writePhaseProfile(stream);
#endif
}

template <typename T>
void launchDubinsWarmKnots(const DubinsKernelArgs<T>& a, const T* frac, Vector<T, 4>* wIn, cudaStream_t stream) {
  if (a.count <= 0) return;
  const std::size_t threads = std::size_t(a.count) * (std::size_t(a.n) + 1);
  const unsigned grid = unsigned((threads + kSmallKernelThreads - 1) / kSmallKernelThreads);
  dubinsWarmKnotsKernel<T><<<grid, kSmallKernelThreads, 0, stream>>>(a, frac, wIn);
  GTO_CUDA_CHECK(cudaGetLastError());
}

template DubinsKernelShape dubinsKernelShape<double>(int, int, int, bool);
template DubinsKernelShape dubinsKernelShape<float>(int, int, int, bool);
template void launchDubinsKernel<double>(const DubinsKernelArgs<double>&, const DubinsKernelShape&, cudaStream_t,
                                         const DubinsKernelReport&);
template void launchDubinsKernel<float>(const DubinsKernelArgs<float>&, const DubinsKernelShape&, cudaStream_t,
                                        const DubinsKernelReport&);
template void launchDubinsWarmKnots<double>(const DubinsKernelArgs<double>&, const double*, Vector<double, 4>*,
                                            cudaStream_t);
template void launchDubinsWarmKnots<float>(const DubinsKernelArgs<float>&, const float*, Vector<float, 4>*,
                                           cudaStream_t);

}  // namespace gto::cuda
