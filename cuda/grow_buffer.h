/// @file
/// GrowBuffer: device or pinned host memory that only grows, for buffers kept between calls.
/// Internal to cuda/ (pulls in the CUDA runtime API through cuda_check.h).
#pragma once

#include <algorithm>
#include <cstddef>

#include "cuda/cuda_check.h"

namespace gto::cuda {

/// Memory that only grows, freed with its owner: device memory (pinned = false) or
/// page-locked host memory for asynchronous copies (pinned = true).
template <bool kPinned>
class GrowBuffer {
 public:
  GrowBuffer() = default;
  GrowBuffer(const GrowBuffer&) = delete;
  GrowBuffer& operator=(const GrowBuffer&) = delete;
  ~GrowBuffer() {
    if (p_ == nullptr) return;
    if (kPinned)
      GTO_CUDA_CHECK_NOTHROW(cudaFreeHost(p_));
    else
      GTO_CUDA_CHECK_NOTHROW(cudaFree(p_));
  }
  /// At least bytes. Growing, it at least doubles (by at most kMaxGrowth beyond what was
  /// asked, at least kMinBytes), so that a planner's growing rounds reallocate a few times,
  /// not every round: freeing device memory waits for the whole device, and pinning host
  /// memory costs time per page.
  void reserve(std::size_t bytes) {
    if (bytes <= bytes_) return;
    bytes = std::max({bytes, std::min(2 * bytes_, bytes + kMaxGrowth), kMinBytes});
    if (p_ != nullptr) {
      if (kPinned)
        GTO_CUDA_CHECK(cudaFreeHost(p_));
      else
        GTO_CUDA_CHECK(cudaFree(p_));
    }
    p_ = nullptr;
    d_ = nullptr;
    bytes_ = 0;
    if (kPinned) {
      GTO_CUDA_CHECK(cudaMallocHost(&p_, bytes));
      // Taken once here, not per use: a kernel that writes into the buffer needs it for
      // every chunk (with unified addressing it is the host address).
      GTO_CUDA_CHECK(cudaHostGetDevicePointer(&d_, p_, 0));
    } else {
      GTO_CUDA_CHECK(cudaMalloc(&p_, bytes));
      d_ = p_;
    }
    bytes_ = bytes;
  }
  /// The memory, as the host addresses it (pinned) or as a device pointer.
  unsigned char* data() const { return static_cast<unsigned char*>(p_); }
  /// The memory as kernels address it (pinned memory is mapped into the device's space).
  unsigned char* deviceData() const { return static_cast<unsigned char*>(d_); }

 private:
  static constexpr std::size_t kMinBytes = std::size_t(64) << 10;
  static constexpr std::size_t kMaxGrowth = std::size_t(64) << 20;
  void* p_ = nullptr;
  void* d_ = nullptr;
  std::size_t bytes_ = 0;
};
using DeviceBuffer = GrowBuffer<false>;
using PinnedBuffer = GrowBuffer<true>;

}  // namespace gto::cuda
