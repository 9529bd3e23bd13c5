/// @file
/// CudaClearance: env/clearance_batch.h's dense trajectory check on the GPU, one block per
/// trajectory, the forest uploaded once. Plain C++ (no CUDA headers). Results are those of
/// env::trajectoryClearance, bit for bit (see clearance_batch.h for why).
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <vector>

#include "cuda/cuda_backend.h"
#include "gto/env/clearance_batch.h"

namespace gto {

/// The GPU checker. Device buffers are kept between calls and grow as needed; calls on one
/// object take turns (a mutex). Every CUDA failure becomes a gto::CudaError.
class CudaClearance final : public env::BatchClearance {
 public:
  /// Copies the forest's trees to CUDA device `device`; throws CudaUnavailable without one.
  explicit CudaClearance(const env::Forest2D& forest, int device = 0);
  /// Frees device memory.
  ~CudaClearance() override;
  /// Not copyable: owns device memory.
  CudaClearance(const CudaClearance&) = delete;
  /// Not copyable: owns device memory.
  CudaClearance& operator=(const CudaClearance&) = delete;
  /// "cuda".
  const char* name() const override { return "cuda"; }
  /// The batch check on the GPU (single poses and rejected trajectories on the host).
  std::vector<env::BatchClearanceResult> check(Span<const Trajectory* const> trajectories, double margin,
                                               double maxStep) override;
  /// Milliseconds of the last check() on the device: upload, kernel, download (CUDA events).
  double lastGpuMs() const { return lastGpuMs_; }
  /// Seconds of all check() calls on the device so far (the sum of their lastGpuMs()).
  double deviceSeconds() const override { return deviceSeconds_.load(std::memory_order_relaxed); }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::mutex mutex_;
  double lastGpuMs_ = 0;
  std::atomic<double> deviceSeconds_{0.0};  ///< written under mutex_, read by anyone
};

}  // namespace gto
