// CudaClearance: packing on the host, the kernel of clearance_kernel.cu, reports back.
#include "cuda/cuda_clearance.h"

#include <cuda_runtime_api.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "cuda/clearance_kernel.h"
#include "cuda/cuda_check.h"
#include "cuda/grow_buffer.h"
#include "gto/parallel_for.h"

namespace gto {

namespace {

/// Validating or packing a trajectory takes a microsecond or two, waking a pool thread some:
/// fewer than this many a thread stay on the calling thread.
constexpr std::size_t kMinTrajectoriesPerThread = 64;

}  // namespace

struct CudaClearance::Impl {
  int device = 0;
  cudaStream_t stream = nullptr;
  cudaEvent_t begin = nullptr, end = nullptr;
  int trees = 0;
  cuda::DeviceBuffer dForest;      // bounds, then the grid's doubles (env::FlatForestData)
  cuda::DeviceBuffer dForestInts;  // the grid's ints
  cuda::DeviceBuffer dIntervals, dFirst, dOut;
  cuda::PinnedBuffer hIntervals, hFirst, hOut;
  env::FlatForest view;  // into dForest
  const env::Forest2D* forest = nullptr;  // the host's copy, for single poses

  ~Impl() {
    if (begin != nullptr) GTO_CUDA_CHECK_NOTHROW(cudaEventDestroy(begin));
    if (end != nullptr) GTO_CUDA_CHECK_NOTHROW(cudaEventDestroy(end));
    if (stream != nullptr) GTO_CUDA_CHECK_NOTHROW(cudaStreamDestroy(stream));
  }
};

CudaClearance::CudaClearance(const env::Forest2D& forest, int device) : impl_(std::make_unique<Impl>()) {
  if (device < 0 || device >= CudaBackend::deviceCount())
    throw CudaUnavailable("CUDA clearance: device " + std::to_string(device) + " requested, " +
                          std::to_string(CudaBackend::deviceCount()) + " usable");
  Impl& m = *impl_;
  m.device = device;
  m.forest = &forest;
  GTO_CUDA_CHECK(cudaSetDevice(device));
  GTO_CUDA_CHECK(cudaStreamCreateWithFlags(&m.stream, cudaStreamNonBlocking));
  GTO_CUDA_CHECK(cudaEventCreate(&m.begin));
  GTO_CUDA_CHECK(cudaEventCreate(&m.end));
  const env::FlatForestData flat = env::flatten(forest);
  m.trees = static_cast<int>(forest.trees().size());
  // Bounds and the grid's doubles in one buffer, its ints in another.
  std::vector<double> reals(flat.bounds);
  reals.insert(reals.end(), flat.reals.begin(), flat.reals.end());
  m.dForest.reserve(reals.size() * sizeof(double));
  GTO_CUDA_CHECK(cudaMemcpy(m.dForest.data(), reals.data(), reals.size() * sizeof(double), cudaMemcpyHostToDevice));
  m.dForestInts.reserve(std::max<std::size_t>(flat.ints.size(), 1) * sizeof(int));
  if (!flat.ints.empty())
    GTO_CUDA_CHECK(
        cudaMemcpy(m.dForestInts.data(), flat.ints.data(), flat.ints.size() * sizeof(int), cudaMemcpyHostToDevice));
  const double* d = reinterpret_cast<const double*>(m.dForest.data());
  m.view = env::flatForestView(flat.shape, d, d + 4, reinterpret_cast<const int*>(m.dForestInts.data()));
}

CudaClearance::~CudaClearance() = default;

std::vector<env::BatchClearanceResult> CudaClearance::check(Span<const Trajectory* const> trajectories,
                                                            double margin, double maxStep) {
  env::checkBatchClearanceArgs(margin, maxStep);
  const double step = maxStep > 0 ? maxStep : env::kDefaultClearanceStep;
  const std::lock_guard<std::mutex> turn(mutex_);
  Impl& m = *impl_;
  const std::size_t n = trajectories.size();
  std::vector<env::BatchClearanceResult> out(n);
  // 1. Validation on all cores (single poses exact on the host, as trajectoryClearance does).
  // Packing on one thread took as long as the GPU's checks of a planner round (some
  // microseconds a trajectory: two sines and cosines a knot, and a copy into staging).
  std::vector<unsigned char> onGpu(n, 0);
  parallelFor(0, n, kMinTrajectoriesPerThread, [&](std::size_t i) {
    const Trajectory* tr = trajectories[i];
    if (tr == nullptr) {
      out[i].error = "BatchClearance: null trajectory";
      return;
    }
    try {
      if (tr->states.size() == 1) {
        out[i].report = env::trajectoryClearance(*m.forest, *tr, margin, maxStep);
        return;
      }
      env::checkClearanceInput(*tr, 0.0, 0.0);
      onGpu[i] = 1;
    } catch (const std::invalid_argument& e) {
      out[i].error = e.what();
    }
  });
  // 2. Where each trajectory's intervals go.
  std::vector<int> first{0};
  std::vector<std::size_t> which;  // out index of each GPU trajectory
  std::size_t intervals = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (onGpu[i] == 0) continue;
    intervals += trajectories[i]->states.size() - 1;
    if (intervals > std::size_t(std::numeric_limits<int>::max()))
      throw std::length_error("CudaClearance: more than 2^31 intervals in one call");
    first.push_back(static_cast<int>(intervals));
    which.push_back(i);
  }
  lastGpuMs_ = 0;
  const int count = static_cast<int>(which.size());
  if (count == 0) return out;
  GTO_CUDA_CHECK(cudaSetDevice(m.device));
  const std::size_t ivBytes = intervals * sizeof(env::PackedInterval);
  const std::size_t firstBytes = first.size() * sizeof(int);
  const std::size_t outBytes = std::size_t(count) * env::kClearanceReduceWidth * sizeof(double);
  m.hIntervals.reserve(ivBytes);
  m.hFirst.reserve(firstBytes);
  m.hOut.reserve(outBytes);
  m.dIntervals.reserve(ivBytes);
  m.dFirst.reserve(firstBytes);
  m.dOut.reserve(outBytes);
  // 3. Packing on all cores, straight into the pinned staging buffer.
  auto* hIv = reinterpret_cast<env::PackedInterval*>(m.hIntervals.data());
  parallelFor(0, which.size(), kMinTrajectoriesPerThread,
              [&](std::size_t p) { env::packIntervalsUnchecked(*trajectories[which[p]], hIv + first[p]); });
  std::memcpy(m.hFirst.data(), first.data(), firstBytes);
  GTO_CUDA_CHECK(cudaEventRecord(m.begin, m.stream));
  GTO_CUDA_CHECK(cudaMemcpyAsync(m.dIntervals.data(), m.hIntervals.data(), ivBytes, cudaMemcpyHostToDevice, m.stream));
  GTO_CUDA_CHECK(cudaMemcpyAsync(m.dFirst.data(), m.hFirst.data(), firstBytes, cudaMemcpyHostToDevice, m.stream));
  cuda::launchClearanceKernel(reinterpret_cast<const env::PackedInterval*>(m.dIntervals.data()),
                              reinterpret_cast<const int*>(m.dFirst.data()), count, m.view, step,
                              reinterpret_cast<double*>(m.dOut.data()), m.stream);
  GTO_CUDA_CHECK(cudaMemcpyAsync(m.hOut.data(), m.dOut.data(), outBytes, cudaMemcpyDeviceToHost, m.stream));
  GTO_CUDA_CHECK(cudaEventRecord(m.end, m.stream));
  GTO_CUDA_CHECK(cudaEventSynchronize(m.end));
  float ms = 0;
  GTO_CUDA_CHECK(cudaEventElapsedTime(&ms, m.begin, m.end));
  lastGpuMs_ = ms;
  deviceSeconds_.store(deviceSeconds_.load(std::memory_order_relaxed) + 1e-3 * ms, std::memory_order_relaxed);
  const double* r = reinterpret_cast<const double*>(m.hOut.data());
  for (int p = 0; p < count; ++p) {
    Vector<double, env::kClearanceReduceWidth> v;
    for (int c = 0; c < env::kClearanceReduceWidth; ++c) v[c] = r[std::size_t(p) * env::kClearanceReduceWidth + c];
    out[which[p]].report = env::clearanceReportOf(v, margin);
  }
  return out;
}

}  // namespace gto
