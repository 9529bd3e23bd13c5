// CudaBackend: packs each chunk of edges into pinned buffers (one problem per start, the
// same starts the CPU backends build), ships it, runs one block per start and turns the
// results into EdgeResults with the CPU backends' own selection code (solveDubinsEdgeFrom).
// kSlots pipeline slots with their own stream and buffers: the host packs the next chunks
// and unpacks the finished ones while the GPU solves those in flight. A batch goes in chunks
// of about a wave; one that fits in a chunk is one chunk (its packing, a fraction of the
// solve since the warm start is sampled on the device, no longer pays for cutting it up).
// The blocks write their results into the slot's pinned host buffer (mapped), each problem
// with a flag once it is there, and the host unpacks every edge whose flags are set while the
// chunk's slower edges still run: a chunk's edges end over its whole solve (4.5 iterations on
// the mean at N = 32 in float, 8 for its slowest), so most of the unpacking is done by the
// time its last block ends.
#include "cuda/cuda_backend.h"

#include <cuda_runtime_api.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <type_traits>
#include <utility>

#include "cuda/cuda_check.h"
#include "cuda/dubins_kernel.h"
#include "cuda/grow_buffer.h"
#include "gto/colloc/dubins_edge.h"
#include "gto/parallel_for.h"

namespace gto {

namespace {

using cuda::DeviceBuffer;
using cuda::PinnedBuffer;

std::size_t alignUp(std::size_t v) { return (v + 255) / 256 * 256; }

/// One pipeline stage: a stream, its buffers and the chunk in flight on it.
struct Slot {
  cudaStream_t stream = nullptr;
  cudaEvent_t done = nullptr;
  cudaEvent_t begin = nullptr;  // timed: from the upload to the kernel's end
  PinnedBuffer hIn;
  PinnedBuffer hOut;  // written by the kernel (mapped host memory), read as its flags are set
  DeviceBuffer dIn, dWork;
  unsigned long long epoch = 0;  // the flags' value for the chunk in flight
  std::size_t edgeBegin = 0, edgeEnd = 0;
  std::vector<std::size_t> first;  // first problem of each edge of the chunk (npos: bad)
  int count = 0;
  bool hostKnots = false;    // some problem's knots come from the host
  bool deviceKnots = false;  // some problem's knots are sampled on the device (warm starts)
  bool busy = false;
};

constexpr std::size_t kNoProblem = std::numeric_limits<std::size_t>::max();
/// Pipeline slots (streams with their own buffers).
constexpr int kSlots = 4;
/// Edges a chunk takes at most by default (all their starts), unless one wave of resident
/// blocks is more. On an H100 (warm start alone, 10^5 edges at N = 32 in float) chunks of one
/// wave (1,056) ran 1.16x to 1.4x faster end to end than quarters of the batch: the slots then
/// finish in order, and the host unpacks and packs while the GPU has the next chunks queued.
/// Half a wave lost it again to the fork-joins of packing, and so did 1,024 starts at eight
/// starts an edge (128 edges: four packing threads; 0.72x). docs/benchmarks.md, tenth session.
/// A batch of fewer edges is one chunk: on an H100 (twelfth session) 1,000 edges in one chunk
/// returned in 1.33 ms (p50; p99 1.53) against 1.54 (1.68-1.73) in four, once the packing took
/// 0.14 ms of it.
constexpr std::size_t kChunkEdgesTarget = 1024;
/// Buffer bytes (host and device, in and out) a chunk takes at most by default.
constexpr std::size_t kMaxChunkBytes = std::size_t(128) << 20;
/// Edges a packing or unpacking thread takes at least (an edge is one to two microseconds,
/// waking a thread of the pool a few).
constexpr std::size_t kMinEdgesPerThread = 32;
/// Edges a thread checks at least (a check is some tens of nanoseconds: 60 us for 1,000 edges
/// on one thread here, a fifth of their packing; waking the spinning pool costs a few).
constexpr std::size_t kMinChecksPerThread = 128;

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// Byte offsets of a chunk of `count` problems in the in and out buffers. The knots come
/// last in the in buffer: a chunk whose knots are all sampled on the device (warm starts)
/// uploads only its problems.
template <typename T>
struct ChunkLayout {
  std::size_t problems = 0, wIn = 0, inBytes = 0;  // in: problems, then knots
  // out: knots, results, defects, flags
  std::size_t wOut = 0, results = 0, defects = 0, done = 0, outBytes = 0;
  ChunkLayout(std::size_t count, int n) {
    const std::size_t knots = count * std::size_t(n + 1) * sizeof(Vector<T, 4>);
    wIn = alignUp(count * sizeof(cuda::DubinsKernelProblem<T>));
    inBytes = alignUp(wIn + knots);
    results = alignUp(knots);
    defects = alignUp(results + count * sizeof(DubinsBlockResult<T>));
    done = alignUp(defects + count * sizeof(DubinsDefectMax));
    outBytes = alignUp(done + count * sizeof(unsigned long long));
  }
};

/// Copies bytes to dev unless they are what the last copy put there (cache): a planner's
/// calls all have the same mesh.
void uploadCached(DeviceBuffer& dev, std::vector<unsigned char>& cache, const void* bytes, std::size_t size) {
  const auto* b = static_cast<const unsigned char*>(bytes);
  if (cache.size() == size && std::equal(cache.begin(), cache.end(), b)) return;
  cache.clear();  // invalid until the copy succeeds
  dev.reserve(size);
  GTO_CUDA_CHECK(cudaMemcpy(dev.data(), bytes, size, cudaMemcpyHostToDevice));
  cache.assign(b, b + size);
}

}  // namespace

struct CudaBackend::Impl {
  int device = 0;
  std::string name;
  std::size_t totalMem = 0;
  Slot slots[kSlots];
  DeviceBuffer dScale, dFrac;
  std::vector<unsigned char> scaleCache, fracCache;  // what dScale and dFrac hold
  CudaSolveTimings timings;
  std::vector<int> startsOf;  // the batch's starts an edge, 0 for a bad one (reused)
  unsigned long long epoch = 0;  // the last chunk's flag value (one more each chunk)
  /// The last launch shape and what it was for: a shape takes five driver calls, and a
  /// planner's calls all have the same one.
  struct ShapeKey {
    bool isFloat = false;
    int n = 0, filterCap = 0, threads = 0;
    bool globalWork = false;
    bool operator==(const ShapeKey& o) const {
      return isFloat == o.isFloat && n == o.n && filterCap == o.filterCap && threads == o.threads &&
             globalWork == o.globalWork;
    }
  };
  ShapeKey shapeKey;
  cuda::DubinsKernelShape cachedShape;  // valid when cachedShape.threads > 0
  int sms = 0;

  template <typename T>
  const cuda::DubinsKernelShape& shapeFor(int n, int filterCap, int threads, bool globalWork) {
    const ShapeKey key{std::is_same<T, float>::value, n, filterCap, threads, globalWork};
    if (cachedShape.threads == 0 || !(key == shapeKey)) {
      cachedShape = cuda::DubinsKernelShape();  // invalid until the queries succeed
      const cuda::DubinsKernelShape s = cuda::dubinsKernelShape<T>(n, filterCap, threads, globalWork);
      cachedShape = s;
      shapeKey = key;
    }
    return cachedShape;
  }

  ~Impl() {
    for (Slot& s : slots) {
      if (s.stream != nullptr) {
        GTO_CUDA_CHECK_NOTHROW(cudaStreamSynchronize(s.stream));
        GTO_CUDA_CHECK_NOTHROW(cudaStreamDestroy(s.stream));
      }
      if (s.done != nullptr) GTO_CUDA_CHECK_NOTHROW(cudaEventDestroy(s.done));
      if (s.begin != nullptr) GTO_CUDA_CHECK_NOTHROW(cudaEventDestroy(s.begin));
    }
  }

  template <typename T>
  void solve(Span<const EdgeQuery> edges, Span<const DubinsCar> cars, const SolveOptions& opt,
             std::size_t chunkStarts, int blockThreads, bool globalWork, EdgeResult* out);
};

int CudaBackend::deviceCount() {
  int count = 0;
  if (cudaGetDeviceCount(&count) != cudaSuccess) {
    (void)cudaGetLastError();  // clear the error: "no device" is an answer here
    return 0;
  }
  return count;
}

CudaBackend::CudaBackend(int device) : impl_(std::make_unique<Impl>()) {
  int count = 0;
  const cudaError_t st = cudaGetDeviceCount(&count);
  if (st != cudaSuccess) {
    (void)cudaGetLastError();
    throw CudaUnavailable(std::string("CUDA backend: no usable CUDA device (") + cudaGetErrorName(st) + ": " +
                          cudaGetErrorString(st) + ")");
  }
  if (device < 0 || device >= count)
    throw CudaUnavailable("CUDA backend: device " + std::to_string(device) + " requested, " +
                          std::to_string(count) + " present");
  impl_->device = device;
  GTO_CUDA_CHECK(cudaSetDevice(device));
  cudaDeviceProp prop;
  GTO_CUDA_CHECK(cudaGetDeviceProperties(&prop, device));
  impl_->name = prop.name;
  impl_->totalMem = prop.totalGlobalMem;
  impl_->sms = prop.multiProcessorCount;
  for (Slot& s : impl_->slots) {
    GTO_CUDA_CHECK(cudaStreamCreateWithFlags(&s.stream, cudaStreamNonBlocking));
    GTO_CUDA_CHECK(cudaEventCreate(&s.done));
    GTO_CUDA_CHECK(cudaEventCreate(&s.begin));
  }
}

CudaBackend::~CudaBackend() = default;

std::string CudaBackend::deviceName() const { return impl_->name; }

CudaKernelInfo CudaBackend::kernelInfo(const SolveOptions& opt) {
  validateSolveOptions(opt);
  const std::lock_guard<std::mutex> turn(mutex_);
  GTO_CUDA_CHECK(cudaSetDevice(impl_->device));
  const bool isFloat = opt.precision == Precision::kFloat;
  const cuda::DubinsKernelShape s =
      isFloat ? impl_->shapeFor<float>(opt.intervals, dubinsBlockOptions<float>(opt).filterCap, blockThreads_,
                                       globalWorkspace_)
              : impl_->shapeFor<double>(opt.intervals, dubinsBlockOptions<double>(opt).filterCap, blockThreads_,
                                        globalWorkspace_);
  CudaKernelInfo info;
  info.threads = s.threads;
  info.workBytes = s.workBytes;
  info.sharedWorkspace = s.shared;
  info.blocksPerSm = s.blocksPerSm;
  info.registers = s.registers;
  info.localBytes = s.localBytes;
  return info;
}

std::vector<EdgeResult> CudaBackend::solve(Span<const EdgeQuery> edges, Span<const DubinsCar> cars,
                                           const SolveOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  validateBatch(cars, opt);
  std::vector<EdgeResult> out(edges.size());
  if (edges.empty()) return out;
  const std::lock_guard<std::mutex> turn(mutex_);
  GTO_CUDA_CHECK(cudaSetDevice(impl_->device));
  if (opt.precision == Precision::kFloat)
    impl_->solve<float>(edges, cars, opt, chunkStarts_, blockThreads_, globalWorkspace_, out.data());
  else
    impl_->solve<double>(edges, cars, opt, chunkStarts_, blockThreads_, globalWorkspace_, out.data());
  impl_->timings.totalMs = msSince(t0);
  return out;
}

void CudaBackend::setBlockThreads(int threads) {
  if (threads != 0 && (threads < 32 || threads > 256 || threads % 32 != 0))
    throw std::invalid_argument("CudaBackend::setBlockThreads(" + std::to_string(threads) +
                                "): 0 or a multiple of 32 in 32..256");
  const std::lock_guard<std::mutex> turn(mutex_);
  blockThreads_ = threads;
}

void CudaBackend::setGlobalWorkspace(bool on) {
  const std::lock_guard<std::mutex> turn(mutex_);
  globalWorkspace_ = on;
}

CudaSolveTimings CudaBackend::lastTimings() {
  const std::lock_guard<std::mutex> turn(mutex_);
  return impl_->timings;
}

std::future<std::vector<EdgeResult>> CudaBackend::submit(std::vector<EdgeQuery> edges, std::vector<DubinsCar> cars,
                                                         SolveOptions opt) {
  return std::async(std::launch::async,
                    [this, e = std::move(edges), c = std::move(cars), o = std::move(opt)] { return solve(e, c, o); });
}

template <typename T>
void CudaBackend::Impl::solve(Span<const EdgeQuery> edges, Span<const DubinsCar> cars, const SolveOptions& opt,
                              std::size_t chunkStarts, int blockThreads, bool globalWork, EdgeResult* out) {
  // A call that threw may have left chunks in flight: wait for them and drop them.
  for (Slot& slot : slots) {
    if (!slot.busy) continue;
    slot.busy = false;
    GTO_CUDA_CHECK(cudaStreamSynchronize(slot.stream));
  }
  const int n = opt.intervals;
  const DubinsBlockOptions<T> bopt = dubinsBlockOptions<T>(opt);
  const cuda::DubinsKernelShape shape = shapeFor<T>(n, bopt.filterCap, blockThreads, globalWork);
  timings = CudaSolveTimings();
  // Each edge checked and its starts counted on every thread, once: the chunks are cut from
  // these counts on one thread (at 10^5 edges the checks on one thread took some milliseconds).
  const auto tCheck = std::chrono::steady_clock::now();
  startsOf.resize(edges.size());
  parallelFor(0, edges.size(), kMinChecksPerThread, [&](std::size_t i) {
    startsOf[i] = checkEdgeQuery(edges[i], cars).empty() ? edgeStartCount(edges[i], opt) : 0;
  });
  timings.packMs += msSince(tCheck);
  const ChunkLayout<T> one(1, n);
  const std::size_t resident = std::size_t(sms) * std::size_t(std::max(1, shape.blocksPerSm));
  // Chunks of whole edges: at most kMaxChunkBytes of buffers (or what was asked), the starts
  // of kChunkEdgesTarget edges or one wave of resident blocks, whichever is more. A chunk
  // closes before the edge that would overflow it.
  if (chunkStarts == 0) {
    const std::size_t byMemory =
        std::clamp<std::size_t>(kMaxChunkBytes / (one.inBytes + one.outBytes), kMaxStarts, std::size_t(1) << 18);
    const std::size_t perEdge = std::size_t(edgeStartCount(EdgeQuery{}, opt));  // an edge without a guess
    const std::size_t wave = std::max(kChunkEdgesTarget * std::max<std::size_t>(perEdge, 1), resident);
    chunkStarts = std::min(byMemory, wave);
  }
  chunkStarts = std::max<std::size_t>(chunkStarts, kMaxStarts + 1);

  // The mesh is the same for every edge.
  const T* scaleDev = nullptr;
  const std::vector<T> scale = edgeMeshScales<T>(opt);
  if (!scale.empty()) {
    uploadCached(dScale, scaleCache, scale.data(), scale.size() * sizeof(T));
    scaleDev = reinterpret_cast<const T*>(dScale.data());
  }
  const std::vector<T> frac = edgeKnotFractions<T>(opt);
  uploadCached(dFrac, fracCache, frac.data(), frac.size() * sizeof(T));
  const T* fracDev = reinterpret_cast<const T*>(dFrac.data());

  // One edge into out[i] from its problems' results in the slot's host buffer.
  auto unpack = [&](const Slot& slot, const ChunkLayout<T>& lay, std::size_t i) {
    const auto* wOut = reinterpret_cast<const Vector<T, 4>*>(slot.hOut.data() + lay.wOut);
    const auto* res = reinterpret_cast<const DubinsBlockResult<T>*>(slot.hOut.data() + lay.results);
    const auto* defects = reinterpret_cast<const DubinsDefectMax*>(slot.hOut.data() + lay.defects);
    const std::size_t first = slot.first[i - slot.edgeBegin];
    out[i] = solveDubinsEdgeFrom<T>(edges[i], cars, opt, [&](int s, const DubinsNlp<T>&, DubinsPoint<T>& xs) {
      const std::size_t p = first + std::size_t(s);
      xs.w.assign(wOut + p * std::size_t(n + 1), wOut + (p + 1) * std::size_t(n + 1));
      xs.h = res[p].h;
      DubinsSolveReport rep = dubinsReport(res[p]);
      rep.defects = defects[p];
      return rep;
    });
  };

  // Unpacks a chunk's edges as their flags come: the calling thread watches the chunk's
  // event (its end, or an error), the pool's threads each sweep their share of the edges
  // until every one is unpacked or the chunk has ended.
  auto finish = [&](Slot& slot) {
    if (!slot.busy) return;
    const auto tWait = std::chrono::steady_clock::now();
    const ChunkLayout<T> lay(std::size_t(slot.count), n);
    const auto* done = reinterpret_cast<const unsigned long long*>(slot.hOut.data() + lay.done);
    const std::size_t edgeCount = slot.edgeEnd - slot.edgeBegin;
    auto ready = [&](std::size_t i) {
      const std::size_t first = slot.first[i - slot.edgeBegin];
      if (first == kNoProblem) return true;  // a bad edge: its status needs no result
      for (int s = 0; s < startsOf[i]; ++s)
        if (__atomic_load_n(done + first + std::size_t(s), __ATOMIC_ACQUIRE) != slot.epoch) return false;
      return true;
    };
    std::atomic<bool> ended{false};
    std::atomic<std::size_t> missing{0};
    cudaError_t status = cudaSuccess;
    auto tEnd = tWait;
    const std::size_t hw = std::max(1u, std::thread::hardware_concurrency());
    const std::size_t sweepers = std::clamp<std::size_t>(edgeCount / kMinEdgesPerThread, 1, std::max<std::size_t>(hw, 2) - 1);
    parallelFor(0, sweepers + 1, 1, [&](std::size_t w) {
      if (w == 0) {
        cudaError_t st;
        while ((st = cudaEventQuery(slot.done)) == cudaErrorNotReady) detail::spinPause();
        status = st;
        tEnd = std::chrono::steady_clock::now();
        ended.store(true, std::memory_order_release);
        return;
      }
      std::vector<std::size_t> pending;
      pending.reserve(edgeCount / sweepers + 1);
      for (std::size_t i = slot.edgeBegin + (w - 1) * edgeCount / sweepers; i < slot.edgeBegin + w * edgeCount / sweepers; ++i)
        pending.push_back(i);
      for (;;) {
        // Read before the sweep: once the chunk has ended, every flag it sets is set.
        const bool over = ended.load(std::memory_order_acquire);
        std::size_t keep = 0;
        for (const std::size_t i : pending) {
          if (ready(i))
            unpack(slot, lay, i);
          else
            pending[keep++] = i;
        }
        pending.resize(keep);
        if (keep == 0) return;
        if (over) {
          missing += keep;
          return;
        }
        detail::spinPause();
      }
    });
    detail::cudaCheck(status, "cudaEventQuery (the end of a chunk)", __FILE__, __LINE__);
    slot.busy = false;
    if (missing.load() != 0)
      throw std::logic_error("CUDA backend: a chunk ended without the results of " + std::to_string(missing.load()) +
                             " edges");
    float gpuMs = 0;
    if (slot.count > 0) GTO_CUDA_CHECK(cudaEventElapsedTime(&gpuMs, slot.begin, slot.done));
    timings.gpuMs += gpuMs;
    timings.waitMs += std::chrono::duration<double, std::milli>(tEnd - tWait).count();
    timings.unpackMs += msSince(tEnd);
  };

  std::size_t e = 0;
  int c = 0;
  for (; e < edges.size(); ++c) {
    Slot& slot = slots[c % kSlots];
    finish(slot);  // chunk c - kSlots: its buffers are free again
    const auto tPack = std::chrono::steady_clock::now();
    // Which edges fit.
    std::size_t count = 0, end = e;
    slot.first.clear();
    slot.hostKnots = slot.deviceKnots = false;
    while (end < edges.size()) {
      const EdgeQuery& q = edges[end];
      const std::size_t starts = std::size_t(startsOf[end]);
      if (count + starts > chunkStarts) break;
      slot.first.push_back(starts > 0 ? count : kNoProblem);
      // Only an edge's last start can be the warm one (edgeStartIsWarm).
      if (starts > 0) {
        slot.hostKnots = slot.hostKnots || !edgeStartIsWarm(q, opt, 0);
        slot.deviceKnots = slot.deviceKnots || edgeStartIsWarm(q, opt, int(starts) - 1);
      }
      count += starts;
      ++end;
    }
    const ChunkLayout<T> lay(count, n);
    slot.hIn.reserve(lay.inBytes);
    slot.hOut.reserve(lay.outBytes);
    slot.dIn.reserve(lay.inBytes);
    // Flags at 0 (the buffer may hold another backend's epochs), the chunk's value after.
    if (count > 0) std::memset(slot.hOut.data() + lay.done, 0, count * sizeof(unsigned long long));
    slot.epoch = ++epoch;
    auto* prob = reinterpret_cast<cuda::DubinsKernelProblem<T>*>(slot.hIn.data() + lay.problems);
    auto* wIn = reinterpret_cast<Vector<T, 4>*>(slot.hIn.data() + lay.wIn);
    parallelFor(e, end, kMinEdgesPerThread, [&](std::size_t i) {
      const std::size_t first = slot.first[i - e];
      if (first == kNoProblem) return;
      const EdgeQuery& q = edges[i];
      for (int s = 0; s < startsOf[i]; ++s) {
        // The warm start's knots are sampled on the device from its path; the others' here.
        cuda::DubinsKernelProblem<T>& pr = prob[first + std::size_t(s)];
        pr.warm = buildEdgeStartParts(q, cars[q.car], opt, s, frac.data(), &pr.head, &pr.warmPath,
                                      wIn + (first + std::size_t(s)) * std::size_t(n + 1));
      }
    });
    timings.packMs += msSince(tPack);
    slot.edgeBegin = e;
    slot.edgeEnd = end;
    slot.count = int(count);
    e = end;
    if (count == 0) {  // only bad edges: nothing to ship
      slot.busy = true;
      GTO_CUDA_CHECK(cudaEventRecord(slot.done, slot.stream));
      continue;
    }
    cuda::DubinsKernelArgs<T> a;
    a.n = n;
    a.count = int(count);
    a.cost = opt.cost;
    a.opt = bopt;
    a.scale = scaleDev;
    a.problems = reinterpret_cast<const cuda::DubinsKernelProblem<T>*>(slot.dIn.data() + lay.problems);
    a.wIn = reinterpret_cast<const Vector<T, 4>*>(slot.dIn.data() + lay.wIn);
    unsigned char* dOut = slot.hOut.deviceData();  // the kernel writes the host buffer
    a.wOut = reinterpret_cast<Vector<T, 4>*>(dOut + lay.wOut);
    a.results = reinterpret_cast<DubinsBlockResult<T>*>(dOut + lay.results);
    cuda::DubinsKernelReport report;
    report.defects = reinterpret_cast<DubinsDefectMax*>(dOut + lay.defects);
    report.done = reinterpret_cast<unsigned long long*>(dOut + lay.done);
    report.epoch = slot.epoch;
    if (!shape.shared) {
      slot.dWork.reserve(std::min(resident, count) * shape.workBytes);
      a.globalWork = slot.dWork.data();
      a.slotBytes = shape.workBytes;
    }
    GTO_CUDA_CHECK(cudaEventRecord(slot.begin, slot.stream));
    GTO_CUDA_CHECK(cudaMemcpyAsync(slot.dIn.data(), slot.hIn.data(), slot.hostKnots ? lay.inBytes : lay.wIn,
                                   cudaMemcpyHostToDevice, slot.stream));
    if (slot.deviceKnots)
      cuda::launchDubinsWarmKnots<T>(a, fracDev, reinterpret_cast<Vector<T, 4>*>(slot.dIn.data() + lay.wIn),
                                     slot.stream);
    cuda::launchDubinsKernel<T>(a, shape, slot.stream, report);
    GTO_CUDA_CHECK(cudaEventRecord(slot.done, slot.stream));
    slot.busy = true;
  }
  for (int k = 0; k < kSlots; ++k) finish(slots[(c + k) % kSlots]);  // oldest first
}

}  // namespace gto
