/// @file
/// Kernels and host side of the ordered 3x3 matrix-product reduction (see matreduce.h).
///
/// Kernel names, for the resource checks: every compile-time-indexed reduction kernel is an
/// instance over gto::detail::StaticOps (its mangled name contains "StaticOps"):
///   matReduceTree<K, StaticOps> (K = 0..3) and matReduceOnePass<StaticOps>.
/// The runtime-indexed ones are matReduceTree<K, DynamicOps>; the Eigen one is
/// matReduceOnePass<EigenOps>; emptyKernel is the launch-cost reference.
#include "matreduce.h"

#include <cooperative_groups.h>
#include <cuda_runtime.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <utility>

#include "cuda_check.h"
#include "gto/linalg.h"

namespace gto {
namespace detail {

constexpr unsigned kFullMask = 0xffffffffu;

// ---- Matrix policies: the same kernel skeletons over three matrix types -------------------

/// The seed's "dynamic" matrix: a float array indexed by run-time loops.
struct DynMat {
  float v[9];
};

/// Runtime-indexed operations on DynMat (loops over i, j, k; the compiler decides what to unroll).
struct DynamicOps {
  using Mat = DynMat;
  __device__ static Mat identity() {
    Mat m;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m.v[i * 3 + j] = (i == j) ? 1.0f : 0.0f;
    return m;
  }
  __device__ static Mat mul(const Mat& a, const Mat& b) {
    Mat c;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        float s = 0.0f;
        for (int k = 0; k < 3; ++k) s += a.v[i * 3 + k] * b.v[k * 3 + j];
        c.v[i * 3 + j] = s;
      }
    return c;
  }
  __device__ static Mat load(const float* p) {
    Mat m;
    for (int k = 0; k < 9; ++k) m.v[k] = p[k];
    return m;
  }
  __device__ static void store(float* p, const Mat& m) {
    for (int k = 0; k < 9; ++k) p[k] = m.v[k];
  }
  __device__ static Mat shflDown(const Mat& m, int delta) {
    Mat r;
    for (int k = 0; k < 9; ++k) r.v[k] = __shfl_down_sync(kFullMask, m.v[k], delta);
    return r;
  }
};

/// Compile-time-indexed operations on gto::Matrix: me<i, j>() and the library's operator*.
struct StaticOps {
  using Mat = Matrix<float, 3, 3>;
  using Entries = std::make_index_sequence<9>;

  template <std::size_t... I>
  __device__ __forceinline__ static Mat load(const float* p, std::index_sequence<I...>) {
    Mat m;
    ((m.template me<I / 3, I % 3>() = p[I]), ...);
    return m;
  }
  template <std::size_t... I>
  __device__ __forceinline__ static void store(float* p, const Mat& m, std::index_sequence<I...>) {
    ((p[I] = m.template me<I / 3, I % 3>()), ...);
  }
  template <std::size_t... I>
  __device__ __forceinline__ static Mat shflDown(const Mat& m, int delta, std::index_sequence<I...>) {
    Mat r;
    ((r.template me<I / 3, I % 3>() = __shfl_down_sync(kFullMask, m.template me<I / 3, I % 3>(), delta)),
     ...);
    return r;
  }

  __device__ static Mat identity() { return Mat::identity(); }
  __device__ static Mat mul(const Mat& a, const Mat& b) {
    Mat c;
    c = a * b;
    return c;
  }
  __device__ static Mat load(const float* p) { return load(p, Entries{}); }
  __device__ static void store(float* p, const Mat& m) { store(p, m, Entries{}); }
  __device__ static Mat shflDown(const Mat& m, int delta) { return shflDown(m, delta, Entries{}); }
};

/// Eigen::Matrix3f in device code (column-major; loads and stores map row-major floats).
struct EigenOps {
  using Mat = Eigen::Matrix3f;
  using RowMajor = Eigen::Matrix<float, 3, 3, Eigen::RowMajor>;
  __device__ static Mat identity() { return Mat::Identity(); }
  __device__ static Mat mul(const Mat& a, const Mat& b) {
    Mat c;
    c.noalias() = a.lazyProduct(b);
    return c;
  }
  __device__ static Mat load(const float* p) { return Mat(Eigen::Map<const RowMajor>(p)); }
  __device__ static void store(float* p, const Mat& m) {
    Eigen::Map<RowMajor> dst(p);
    dst = m;
  }
  __device__ static Mat shflDown(const Mat& m, int delta) {
    Mat r;
#pragma unroll
    for (int k = 0; k < 9; ++k) r.data()[k] = __shfl_down_sync(kFullMask, m.data()[k], delta);
    return r;
  }
};

// ---- Tree kernels 0-3: one matrix per thread, one block per 256, one launch per level ------

constexpr int kTreeThreads = 256;
constexpr int kTreeLog2 = 8;
static_assert(1 << kTreeLog2 == kTreeThreads, "tree block size must be a power of two");

/// Ordered product of in[b*256 .. b*256+255] (identity past count) into out[b], per block b.
/// K = 0: interleaved, divergent (tid % 2s). K = 1: interleaved, contiguous threads (i = 2s*tid).
/// K = 2: sequential addressing (tid, tid + s), conflict-free since a matrix is 9 words (odd);
/// for an ordered product each matrix is placed at the bit-reversed thread index, so that the
/// pairs (p, p + s) are always adjacent ranges. K = 3: as 2, last warp by shuffles.
template <int K, class Ops>
__global__ void __launch_bounds__(kTreeThreads) matReduceTree(const float* __restrict__ in,
                                                              float* __restrict__ out, int count) {
  using Mat = typename Ops::Mat;
  __shared__ alignas(16) float smem[kTreeThreads * 9];
  Mat* sm = reinterpret_cast<Mat*>(smem);
  const int tid = static_cast<int>(threadIdx.x);
  const int e = static_cast<int>(blockIdx.x) * kTreeThreads + tid;
  const Mat m = e < count ? Ops::load(in + 9 * static_cast<std::int64_t>(e)) : Ops::identity();

  if constexpr (K == 0) {
    sm[tid] = m;
    __syncthreads();
    for (int s = 1; s < kTreeThreads; s *= 2) {
      if (tid % (2 * s) == 0) sm[tid] = Ops::mul(sm[tid], sm[tid + s]);
      __syncthreads();
    }
    if (tid == 0) Ops::store(out + 9 * blockIdx.x, sm[0]);
  } else if constexpr (K == 1) {
    sm[tid] = m;
    __syncthreads();
    for (int s = 1; s < kTreeThreads; s *= 2) {
      const int i = 2 * s * tid;
      if (i < kTreeThreads) sm[i] = Ops::mul(sm[i], sm[i + s]);
      __syncthreads();
    }
    if (tid == 0) Ops::store(out + 9 * blockIdx.x, sm[0]);
  } else {
    sm[__brev(static_cast<unsigned>(tid)) >> (32 - kTreeLog2)] = m;
    __syncthreads();
    constexpr int kLastBarrierStride = K == 2 ? 0 : 32;
    for (int s = kTreeThreads / 2; s > kLastBarrierStride; s >>= 1) {
      if (tid < s) sm[tid] = Ops::mul(sm[tid], sm[tid + s]);
      __syncthreads();
    }
    if constexpr (K == 2) {
      if (tid == 0) Ops::store(out + 9 * blockIdx.x, sm[0]);
    } else if (tid < 32) {
      // Warp 0 alone: strides 32 .. 1 without barriers; lane l pairs with lane l + s.
      Mat v = Ops::mul(sm[tid], sm[tid + 32]);
#pragma unroll
      for (int s = 16; s > 0; s >>= 1) v = Ops::mul(v, Ops::shflDown(v, s));
      if (tid == 0) Ops::store(out + 9 * blockIdx.x, v);
    }
  }
}

// ---- One-pass kernel ----------------------------------------------------------------------
//
// A block owns a contiguous run of tiles of 1024 matrices (36 KB). Tiles are copied into a
// double buffer in shared memory by cp.async (16 bytes a thread, coalesced, no registers held),
// the next tile in flight while the current one is multiplied. Each thread multiplies its 4
// consecutive matrices (read back as 9 conflict-free float4), a warp combines its 32 threads'
// products by shuffles in lane order, warp 0 combines the 8 warps' products, and thread 0 keeps
// the running product of the block's tiles. Each block writes its partial; the last block to
// finish (threadfence + atomic ticket) multiplies the partials in block order and resets the
// ticket counter, so back-to-back launches need no memset. A grid of at most 8 blocks is
// launched as one cluster instead and combines in block 0's shared memory (cluster barrier).

constexpr int kOnePassThreads = 256;
constexpr int kOnePassWarps = kOnePassThreads / 32;
constexpr int kPerThread = 4;                                 // matrices per thread per tile
constexpr int kTileMats = kOnePassThreads * kPerThread;       // 1024
constexpr int kTileVec4 = kTileMats * 9 / 4;                  // 2304 float4
constexpr int kVec4PerThread = kTileVec4 / kOnePassThreads;   // 9
/// Dynamic shared memory of a one-pass block: two tiles.
constexpr int kOnePassSmemBytes = 2 * kTileVec4 * static_cast<int>(sizeof(float4));
static_assert(kPerThread * 9 % 4 == 0 && (kPerThread * 9 / 4) % 2 == 1,
              "a thread's matrices must be whole float4s, an odd number of them (no bank conflicts)");

/// Arguments of matReduceOnePass.
struct OnePassArgs {
  const float* in;     ///< n row-major matrices, 16-byte aligned
  int n;               ///< number of matrices, > 0
  float* partials;     ///< gridDim.x matrices, one per block
  unsigned* counter;   ///< ticket counter, 0 between launches
  float* out;          ///< the product, 9 floats
  int clustered;       ///< 1: the grid is one thread-block cluster (at most kMaxCluster blocks)
};

/// Largest grid combined through distributed shared memory (the portable cluster size).
constexpr int kMaxCluster = 8;

/// Entry r (0..8) of a row-major 3x3 identity.
__device__ __forceinline__ float identityEntry(int r) { return (r == 0 || r == 4 || r == 8) ? 1.0f : 0.0f; }

/// 16-byte asynchronous copy global -> shared, cached in L2 only.
__device__ __forceinline__ void cpAsync16(float4* smem, const float4* gmem) {
  const unsigned s = static_cast<unsigned>(__cvta_generic_to_shared(smem));
  asm volatile("cp.async.cg.shared.global [%0], [%1], 16;\n" ::"r"(s), "l"(gmem) : "memory");
}
__device__ __forceinline__ void cpAsyncCommit() { asm volatile("cp.async.commit_group;\n" ::: "memory"); }
/// Waits until at most one committed group of this thread's copies is still in flight.
__device__ __forceinline__ void cpAsyncWaitAllButOne() { asm volatile("cp.async.wait_group 1;\n" ::: "memory"); }

/// Starts filling `dst` with tile `tile` of src (count matrices in all); entries past count
/// become identity matrices. A full tile of the input goes by cp.async; the last, partial tile
/// and the partials (kCoherent: written by other blocks of this launch, read through L2 only)
/// go through registers.
template <bool kCoherent>
__device__ __forceinline__ void fillTile(float4* dst, const float* src, int count, std::int64_t tile) {
  const int tid = static_cast<int>(threadIdx.x);
  const std::int64_t first = tile * kTileMats;
  const int mats = static_cast<int>(min(static_cast<std::int64_t>(kTileMats), count - first));
  const float* base = src + first * 9;
  if (!kCoherent && mats == kTileMats) {
    const float4* base4 = reinterpret_cast<const float4*>(base);
#pragma unroll
    for (int k = 0; k < kVec4PerThread; ++k) cpAsync16(dst + k * kOnePassThreads + tid, base4 + k * kOnePassThreads + tid);
    return;
  }
  const int valid = 9 * mats;
#pragma unroll 1  // the rare path: one float4 at a time keeps its registers few
  for (int k = 0; k < kVec4PerThread; ++k) {
    const int f = 4 * (k * kOnePassThreads + tid);
    float c[4];
#pragma unroll
    for (int q = 0; q < 4; ++q) c[q] = f + q < valid ? __ldcg(base + f + q) : identityEntry((f + q) % 9);
    dst[k * kOnePassThreads + tid] = make_float4(c[0], c[1], c[2], c[3]);
  }
}

/// Cluster barrier, first half: this thread has started (no ordering of memory).
__device__ __forceinline__ void clusterArriveRelaxed() {
  asm volatile("barrier.cluster.arrive.relaxed.aligned;\n" ::: "memory");
}
/// Cluster barrier, second half: every thread of the cluster has arrived.
__device__ __forceinline__ void clusterWait() { asm volatile("barrier.cluster.wait.aligned;\n" ::: "memory"); }

/// Ordered product over lanes 0..kLanes-1 by shuffles; lane 0 gets it.
template <class Ops, int kLanes>
__device__ __forceinline__ typename Ops::Mat warpProduct(typename Ops::Mat p) {
#pragma unroll
  for (int off = 1; off < kLanes; off *= 2) p = Ops::mul(p, Ops::shflDown(p, off));
  return p;
}

/// Ordered product of the tiles [t0, t1) of src, through the two shared tiles; valid in thread 0.
template <class Ops, bool kCoherent>
__device__ __forceinline__ typename Ops::Mat blockProduct(float4* tiles, float* warpSm, const float* src,
                                                          int count, std::int64_t t0, std::int64_t t1) {
  using Mat = typename Ops::Mat;
  const int tid = static_cast<int>(threadIdx.x);
  const int lane = tid & 31;
  const int warp = tid >> 5;
  Mat acc = Ops::identity();
  if (t0 < t1) fillTile<kCoherent>(tiles, src, count, t0);
  cpAsyncCommit();
  for (std::int64_t t = t0; t < t1; ++t) {
    const float4* cur = tiles + ((t - t0) & 1) * kTileVec4;
    // The other buffer was last read before the previous iteration's second barrier.
    if (t + 1 < t1) fillTile<kCoherent>(tiles + ((t + 1 - t0) & 1) * kTileVec4, src, count, t + 1);
    cpAsyncCommit();
    cpAsyncWaitAllButOne();  // this thread's copies of tile t have landed
    __syncthreads();         // ... and everyone's

    float f[kPerThread * 9];
#pragma unroll
    for (int k = 0; k < kVec4PerThread; ++k) {
      const float4 v = cur[tid * kVec4PerThread + k];
      f[4 * k] = v.x;
      f[4 * k + 1] = v.y;
      f[4 * k + 2] = v.z;
      f[4 * k + 3] = v.w;
    }
    Mat p = Ops::load(f);
#pragma unroll
    for (int m = 1; m < kPerThread; ++m) p = Ops::mul(p, Ops::load(f + 9 * m));
    p = warpProduct<Ops, 32>(p);
    if (lane == 0) Ops::store(warpSm + 9 * warp, p);
    __syncthreads();
    if (warp == 0) {
      Mat q = lane < kOnePassWarps ? Ops::load(warpSm + 9 * lane) : Ops::identity();
      q = warpProduct<Ops, kOnePassWarps>(q);
      if (lane == 0) acc = Ops::mul(acc, q);
    }
  }
  return acc;
}

/// One launch: blocks reduce contiguous runs of tiles, the last block to finish combines them
/// (or block 0 of the one cluster, when a.clustered). Needs kOnePassSmemBytes of dynamic
/// shared memory; a clustered launch needs cluster dimension gridDim.x.
template <class Ops>
__global__ void __launch_bounds__(kOnePassThreads) matReduceOnePass(OnePassArgs a) {
  using Mat = typename Ops::Mat;
  extern __shared__ float4 tiles[];
  __shared__ float warpSm[kOnePassWarps * 9];
  __shared__ float clusterSm[kMaxCluster * 9];  // block 0's copy receives every block's partial
  __shared__ bool isLast;
  const int tid = static_cast<int>(threadIdx.x);
  if (a.clustered) clusterArriveRelaxed();  // waited for before touching another block's memory
  const std::int64_t numTiles = (static_cast<std::int64_t>(a.n) + kTileMats - 1) / kTileMats;
  const std::int64_t t0 = numTiles * blockIdx.x / gridDim.x;
  const std::int64_t t1 = numTiles * (blockIdx.x + 1) / gridDim.x;
  const Mat acc = blockProduct<Ops, false>(tiles, warpSm, a.in, a.n, t0, t1);
  if (gridDim.x == 1) {
    if (tid == 0) Ops::store(a.out, acc);
    return;
  }
  if (a.clustered) {
    // Small grids (n <= 8 tiles): partials go straight into block 0's shared memory; one
    // cluster barrier instead of a device-wide fence, an atomic and a read back through L2.
    cooperative_groups::cluster_group cluster = cooperative_groups::this_cluster();
    const unsigned rank = cluster.block_rank();
    clusterWait();  // every block of the cluster runs, so block 0's shared memory exists
    if (tid == 0) Ops::store(cluster.map_shared_rank(clusterSm, 0) + 9 * rank, acc);
    cluster.sync();  // release the partials to block 0, which acquires them
    if (rank == 0 && tid < 32) {
      const int blocks = static_cast<int>(cluster.num_blocks());
      Mat q = tid < blocks ? Ops::load(clusterSm + 9 * tid) : Ops::identity();
      q = warpProduct<Ops, kMaxCluster>(q);
      if (tid == 0) Ops::store(a.out, q);
    }
    return;
  }
  if (tid == 0) {
    Ops::store(a.partials + 9 * blockIdx.x, acc);
    __threadfence();  // the partial is visible device-wide before the ticket is taken
    isLast = atomicAdd(a.counter, 1u) == gridDim.x - 1;
    if (isLast) __threadfence();  // ... and every other block's partial is visible here;
  }                               // the barrier passes that on to the rest of the block
  __syncthreads();
  if (!isLast) return;
  const int blocks = static_cast<int>(gridDim.x);
  Mat total;
  if (blocks <= 32) {
    if (tid >= 32) return;
    total = Ops::identity();
    if (tid < blocks) {
      float f[9];
#pragma unroll
      for (int k = 0; k < 9; ++k) f[k] = __ldcg(a.partials + 9 * tid + k);
      total = Ops::load(f);
    }
    total = warpProduct<Ops, 32>(total);
  } else {
    total = blockProduct<Ops, true>(tiles, warpSm, a.partials, blocks, 0, (blocks + kTileMats - 1) / kTileMats);
  }
  if (tid == 0) {
    Ops::store(a.out, total);
    *a.counter = 0;
  }
}

/// Launch-cost reference.
__global__ void emptyKernel() {}

}  // namespace detail

// ---- Host side ----------------------------------------------------------------------------

namespace {

using detail::DynamicOps;
using detail::EigenOps;
using detail::StaticOps;

/// A kernel's entry point for cudaFuncGetAttributes and its launch geometry.
struct KernelEntry {
  const void* func;
  int threads;
};

KernelEntry entryOf(MatReduceKernel kernel) {
  using detail::matReduceOnePass;
  using detail::matReduceTree;
  constexpr int tree = detail::kTreeThreads;
  switch (kernel) {
    case MatReduceKernel::kDynamic0: return {reinterpret_cast<const void*>(&matReduceTree<0, DynamicOps>), tree};
    case MatReduceKernel::kDynamic1: return {reinterpret_cast<const void*>(&matReduceTree<1, DynamicOps>), tree};
    case MatReduceKernel::kDynamic2: return {reinterpret_cast<const void*>(&matReduceTree<2, DynamicOps>), tree};
    case MatReduceKernel::kDynamic3: return {reinterpret_cast<const void*>(&matReduceTree<3, DynamicOps>), tree};
    case MatReduceKernel::kStatic0: return {reinterpret_cast<const void*>(&matReduceTree<0, StaticOps>), tree};
    case MatReduceKernel::kStatic1: return {reinterpret_cast<const void*>(&matReduceTree<1, StaticOps>), tree};
    case MatReduceKernel::kStatic2: return {reinterpret_cast<const void*>(&matReduceTree<2, StaticOps>), tree};
    case MatReduceKernel::kStatic3: return {reinterpret_cast<const void*>(&matReduceTree<3, StaticOps>), tree};
    case MatReduceKernel::kOnePass:
      return {reinterpret_cast<const void*>(&matReduceOnePass<StaticOps>), detail::kOnePassThreads};
    case MatReduceKernel::kEigenOnePass:
      return {reinterpret_cast<const void*>(&matReduceOnePass<EigenOps>), detail::kOnePassThreads};
  }
  throw std::invalid_argument("unknown MatReduceKernel " + std::to_string(static_cast<int>(kernel)));
}

/// Device buffer of T, freed on destruction.
template <class T>
class DeviceBuffer {
 public:
  explicit DeviceBuffer(std::size_t count) {
    GTO_CUDA_CHECK(cudaMalloc(reinterpret_cast<void**>(&ptr_), std::max<std::size_t>(count, 1) * sizeof(T)));
  }
  ~DeviceBuffer() { GTO_CUDA_CHECK_NOTHROW(cudaFree(ptr_)); }
  DeviceBuffer(const DeviceBuffer&) = delete;
  DeviceBuffer& operator=(const DeviceBuffer&) = delete;
  T* get() const { return ptr_; }

 private:
  T* ptr_ = nullptr;
};

/// A CUDA event, destroyed on destruction.
class Event {
 public:
  Event() { GTO_CUDA_CHECK(cudaEventCreate(&ev_)); }
  ~Event() { GTO_CUDA_CHECK_NOTHROW(cudaEventDestroy(ev_)); }
  Event(const Event&) = delete;
  Event& operator=(const Event&) = delete;
  cudaEvent_t get() const { return ev_; }

 private:
  cudaEvent_t ev_ = nullptr;
};

double elapsedUs(const Event& a, const Event& b) {
  float ms = 0;
  GTO_CUDA_CHECK(cudaEventElapsedTime(&ms, a.get(), b.get()));
  return 1000.0 * ms;
}

/// Times `call` (which enqueues on stream): warm-up, one back-to-back loop between two events
/// for the mean, one loop with an event between calls for the median.
template <class F>
MatReduceTiming timeCalls(cudaStream_t stream, F&& call, int warmup, int calls) {
  if (calls < 1) throw std::invalid_argument("timing needs calls >= 1, got " + std::to_string(calls));
  for (int i = 0; i < warmup; ++i) call();
  GTO_CUDA_CHECK(cudaStreamSynchronize(stream));
  MatReduceTiming t;
  t.calls = calls;
  {
    Event start, stop;
    GTO_CUDA_CHECK(cudaEventRecord(start.get(), stream));
    for (int i = 0; i < calls; ++i) call();
    GTO_CUDA_CHECK(cudaEventRecord(stop.get(), stream));
    GTO_CUDA_CHECK(cudaEventSynchronize(stop.get()));
    t.meanUs = elapsedUs(start, stop) / calls;
  }
  std::vector<Event> marks(static_cast<std::size_t>(calls) + 1);
  for (int i = 0; i < calls; ++i) {
    GTO_CUDA_CHECK(cudaEventRecord(marks[i].get(), stream));
    call();
  }
  GTO_CUDA_CHECK(cudaEventRecord(marks[calls].get(), stream));
  GTO_CUDA_CHECK(cudaEventSynchronize(marks[calls].get()));
  std::vector<double> per(calls);
  for (int i = 0; i < calls; ++i) per[i] = elapsedUs(marks[i], marks[i + 1]);
  std::nth_element(per.begin(), per.begin() + calls / 2, per.end());
  t.medianUs = per[calls / 2];
  if (calls % 2 == 0) t.medianUs = 0.5 * (t.medianUs + *std::max_element(per.begin(), per.begin() + calls / 2));
  return t;
}

constexpr std::size_t kMaxMatrices = std::size_t{1} << 28;

}  // namespace

std::vector<MatReduceKernel> allMatReduceKernels() {
  return {MatReduceKernel::kDynamic0, MatReduceKernel::kDynamic1, MatReduceKernel::kDynamic2,
          MatReduceKernel::kDynamic3, MatReduceKernel::kStatic0,  MatReduceKernel::kStatic1,
          MatReduceKernel::kStatic2,  MatReduceKernel::kStatic3,  MatReduceKernel::kOnePass,
          MatReduceKernel::kEigenOnePass};
}

std::string matReduceKernelName(MatReduceKernel kernel) {
  switch (kernel) {
    case MatReduceKernel::kDynamic0: return "dynamic0";
    case MatReduceKernel::kDynamic1: return "dynamic1";
    case MatReduceKernel::kDynamic2: return "dynamic2";
    case MatReduceKernel::kDynamic3: return "dynamic3";
    case MatReduceKernel::kStatic0: return "static0";
    case MatReduceKernel::kStatic1: return "static1";
    case MatReduceKernel::kStatic2: return "static2";
    case MatReduceKernel::kStatic3: return "static3";
    case MatReduceKernel::kOnePass: return "onepass";
    case MatReduceKernel::kEigenOnePass: return "eigen";
  }
  throw std::invalid_argument("unknown MatReduceKernel " + std::to_string(static_cast<int>(kernel)));
}

MatReduceResources matReduceResources(MatReduceKernel kernel) {
  const KernelEntry e = entryOf(kernel);
  cudaFuncAttributes attr{};
  GTO_CUDA_CHECK(cudaFuncGetAttributes(&attr, e.func));
  MatReduceResources r;
  r.registers = attr.numRegs;
  r.localBytes = attr.localSizeBytes;
  r.sharedBytes = attr.sharedSizeBytes;
  r.threadsPerBlock = e.threads;
  return r;
}

int matReduceDeviceCount() {
  int count = 0;
  if (cudaGetDeviceCount(&count) != cudaSuccess) {
    (void)cudaGetLastError();  // clear the sticky-free error: "no device" is an answer here
    return 0;
  }
  return count;
}

MatReduceDeviceInfo matReduceDeviceInfo() {
  cudaDeviceProp prop{};
  GTO_CUDA_CHECK(cudaGetDeviceProperties(&prop, 0));
  MatReduceDeviceInfo info;
  info.name = prop.name;
  info.ccMajor = prop.major;
  info.ccMinor = prop.minor;
  info.smCount = prop.multiProcessorCount;
  info.l2Bytes = static_cast<std::size_t>(prop.l2CacheSize);
  GTO_CUDA_CHECK(cudaDriverGetVersion(&info.driverVersion));
  GTO_CUDA_CHECK(cudaRuntimeGetVersion(&info.runtimeVersion));
  return info;
}

struct MatReduceDevice::Impl {
  std::size_t n;
  int n32;
  int onePassBlocks[2] = {1, 1};        // StaticOps, EigenOps
  bool onePassClustered[2] = {false, false};  // grid launched as one cluster
  DeviceBuffer<float> in;
  DeviceBuffer<float> levelA;  // tree kernels: partial products of one level
  DeviceBuffer<float> levelB;  // ... and of the next
  DeviceBuffer<float> partials;
  DeviceBuffer<float> out;
  DeviceBuffer<unsigned> counter;
  std::unique_ptr<DeviceBuffer<float>> copyDst;
  cudaStream_t stream = nullptr;

  Impl(const float* host, std::size_t count)
      : n(count),
        n32(static_cast<int>(count)),
        in(9 * count),
        levelA(9 * ((count + detail::kTreeThreads - 1) / detail::kTreeThreads)),
        levelB(9 * ((count + detail::kTreeThreads - 1) / detail::kTreeThreads)),
        partials(9 * static_cast<std::size_t>(maxOnePassBlocks())),
        out(9),
        counter(1) {
    GTO_CUDA_CHECK(cudaStreamCreateWithFlags(&stream, cudaStreamNonBlocking));
    GTO_CUDA_CHECK(cudaMemcpy(in.get(), host, 9 * n * sizeof(float), cudaMemcpyHostToDevice));
    GTO_CUDA_CHECK(cudaMemset(counter.get(), 0, sizeof(unsigned)));
    const std::int64_t tiles = (static_cast<std::int64_t>(n) + detail::kTileMats - 1) / detail::kTileMats;
    const void* funcs[2] = {entryOf(MatReduceKernel::kOnePass).func, entryOf(MatReduceKernel::kEigenOnePass).func};
    for (int i = 0; i < 2; ++i) {
      GTO_CUDA_CHECK(cudaFuncSetAttribute(funcs[i], cudaFuncAttributeMaxDynamicSharedMemorySize,
                                          detail::kOnePassSmemBytes));
      int perSm = 0;
      GTO_CUDA_CHECK(cudaOccupancyMaxActiveBlocksPerMultiprocessor(&perSm, funcs[i], detail::kOnePassThreads,
                                                                   detail::kOnePassSmemBytes));
      const std::int64_t resident = static_cast<std::int64_t>(std::max(perSm, 1)) * smCount();
      onePassBlocks[i] = static_cast<int>(std::min(tiles, resident));
      if (onePassBlocks[i] > 1 && onePassBlocks[i] <= detail::kMaxCluster) {
        cudaLaunchAttribute cluster = clusterAttribute(onePassBlocks[i]);
        const cudaLaunchConfig_t config = onePassConfig(onePassBlocks[i], &cluster);
        int clusters = 0;
        GTO_CUDA_CHECK(cudaOccupancyMaxActiveClusters(&clusters, funcs[i], &config));
        onePassClustered[i] = clusters > 0;  // else the ticket path, which always fits
      }
    }
  }
  ~Impl() { GTO_CUDA_CHECK_NOTHROW(cudaStreamDestroy(stream)); }

  static int smCount() {
    int device = 0, sms = 0;
    GTO_CUDA_CHECK(cudaGetDevice(&device));
    GTO_CUDA_CHECK(cudaDeviceGetAttribute(&sms, cudaDevAttrMultiProcessorCount, device));
    return sms;
  }
  /// An upper bound on the one-pass grid: every SM full of blocks (2048 threads each).
  static int maxOnePassBlocks() { return smCount() * (2048 / detail::kOnePassThreads); }

  template <int K, class Ops>
  const float* tree() {
    const float* src = in.get();
    float* dst = levelA.get();
    int count = n32;
    do {
      const int blocks = (count + detail::kTreeThreads - 1) / detail::kTreeThreads;
      detail::matReduceTree<K, Ops><<<blocks, detail::kTreeThreads, 0, stream>>>(src, dst, count);
      GTO_CUDA_CHECK(cudaGetLastError());
      src = dst;
      dst = dst == levelA.get() ? levelB.get() : levelA.get();
      count = blocks;
    } while (count > 1);
    return src;
  }

  static cudaLaunchAttribute clusterAttribute(int blocks) {
    cudaLaunchAttribute cluster{};
    cluster.id = cudaLaunchAttributeClusterDimension;
    cluster.val.clusterDim.x = static_cast<unsigned>(blocks);
    cluster.val.clusterDim.y = 1;
    cluster.val.clusterDim.z = 1;
    return cluster;
  }
  /// Launch configuration of the one-pass kernel; a cluster of the whole grid if `cluster`.
  cudaLaunchConfig_t onePassConfig(int blocks, cudaLaunchAttribute* cluster) const {
    cudaLaunchConfig_t config{};
    config.gridDim = dim3(static_cast<unsigned>(blocks));
    config.blockDim = dim3(detail::kOnePassThreads);
    config.dynamicSmemBytes = detail::kOnePassSmemBytes;
    config.stream = stream;
    config.attrs = cluster;
    config.numAttrs = cluster ? 1 : 0;
    return config;
  }

  template <class Ops>
  const float* onePass(int which) {
    const int blocks = onePassBlocks[which];
    const bool clustered = onePassClustered[which];
    const detail::OnePassArgs args{in.get(), n32, partials.get(), counter.get(), out.get(), clustered ? 1 : 0};
    cudaLaunchAttribute cluster = clusterAttribute(blocks);
    const cudaLaunchConfig_t config = onePassConfig(blocks, clustered ? &cluster : nullptr);
    GTO_CUDA_CHECK(cudaLaunchKernelEx(&config, detail::matReduceOnePass<Ops>, args));
    return out.get();
  }

  /// Enqueues one full reduction; returns where its result will be.
  const float* launch(MatReduceKernel kernel) {
    switch (kernel) {
      case MatReduceKernel::kDynamic0: return tree<0, DynamicOps>();
      case MatReduceKernel::kDynamic1: return tree<1, DynamicOps>();
      case MatReduceKernel::kDynamic2: return tree<2, DynamicOps>();
      case MatReduceKernel::kDynamic3: return tree<3, DynamicOps>();
      case MatReduceKernel::kStatic0: return tree<0, StaticOps>();
      case MatReduceKernel::kStatic1: return tree<1, StaticOps>();
      case MatReduceKernel::kStatic2: return tree<2, StaticOps>();
      case MatReduceKernel::kStatic3: return tree<3, StaticOps>();
      case MatReduceKernel::kOnePass: return onePass<StaticOps>(0);
      case MatReduceKernel::kEigenOnePass: return onePass<EigenOps>(1);
    }
    throw std::invalid_argument("unknown MatReduceKernel " + std::to_string(static_cast<int>(kernel)));
  }
};

namespace {
std::size_t checkedSize(std::size_t n) {
  if (n == 0) throw std::invalid_argument("MatReduceDevice needs at least one matrix, got 0");
  if (n > kMaxMatrices)
    throw std::invalid_argument("MatReduceDevice supports at most " + std::to_string(kMaxMatrices) +
                                " matrices, got " + std::to_string(n));
  return n;
}
}  // namespace

MatReduceDevice::MatReduceDevice(const float* matrices, std::size_t n)
    : impl_(std::make_unique<Impl>(matrices, checkedSize(n))) {}

MatReduceDevice::~MatReduceDevice() = default;

std::size_t MatReduceDevice::size() const { return impl_->n; }

int MatReduceDevice::onePassBlocks() const { return impl_->onePassBlocks[0]; }

bool MatReduceDevice::onePassClustered() const { return impl_->onePassClustered[0]; }

std::array<float, 9> MatReduceDevice::reduce(MatReduceKernel kernel) {
  // Poison every place a result can land (0xff bytes are NaNs), so an unwritten one shows.
  GTO_CUDA_CHECK(cudaMemsetAsync(impl_->out.get(), 0xff, 9 * sizeof(float), impl_->stream));
  GTO_CUDA_CHECK(cudaMemsetAsync(impl_->levelA.get(), 0xff, 9 * sizeof(float), impl_->stream));
  GTO_CUDA_CHECK(cudaMemsetAsync(impl_->levelB.get(), 0xff, 9 * sizeof(float), impl_->stream));
  const float* result = impl_->launch(kernel);
  std::array<float, 9> host{};
  GTO_CUDA_CHECK(cudaMemcpyAsync(host.data(), result, sizeof(host), cudaMemcpyDeviceToHost, impl_->stream));
  GTO_CUDA_CHECK(cudaStreamSynchronize(impl_->stream));
  return host;
}

MatReduceTiming MatReduceDevice::time(MatReduceKernel kernel, int warmup, int calls) {
  return timeCalls(impl_->stream, [&] { impl_->launch(kernel); }, warmup, calls);
}

MatReduceTiming MatReduceDevice::timeEmptyKernel(int warmup, int calls) {
  return timeCalls(
      impl_->stream,
      [&] {
        detail::emptyKernel<<<1, 1, 0, impl_->stream>>>();
        GTO_CUDA_CHECK(cudaGetLastError());
      },
      warmup, calls);
}

MatReduceTiming MatReduceDevice::timeCopy(int warmup, int calls) {
  if (!impl_->copyDst) impl_->copyDst = std::make_unique<DeviceBuffer<float>>(9 * impl_->n);
  const std::size_t bytes = 9 * impl_->n * sizeof(float);
  return timeCalls(
      impl_->stream,
      [&] {
        GTO_CUDA_CHECK(cudaMemcpyAsync(impl_->copyDst->get(), impl_->in.get(), bytes, cudaMemcpyDeviceToDevice,
                                       impl_->stream));
      },
      warmup, calls);
}

}  // namespace gto
