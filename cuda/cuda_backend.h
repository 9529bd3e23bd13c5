/// @file
/// CudaBackend: the batch interface of colloc/backend.h on the GPU, one thread block per
/// start. Plain C++ (no CUDA headers): planners and demos include it. Every CUDA failure
/// becomes a gto::CudaError (a std::runtime_error naming the call and the CUDA message).
#pragma once

#include <cstddef>
#include <future>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "gto/colloc/backend.h"

namespace gto {

/// No usable CUDA device at run time (no GPU, no driver, or the device cannot be used).
class CudaUnavailable : public std::runtime_error {
 public:
  /// what() says why.
  explicit CudaUnavailable(const std::string& why) : std::runtime_error(why) {}
};

/// What a launch of the solver kernel looks like for some options, as the backend runs it.
struct CudaKernelInfo {
  int threads = 0;             ///< threads per block (one block per start)
  std::size_t workBytes = 0;   ///< solver workspace per block, bytes
  bool sharedWorkspace = false;  ///< workspace in shared memory (else global memory)
  int blocksPerSm = 0;         ///< resident blocks per SM
  int registers = 0;           ///< registers per thread
  std::size_t localBytes = 0;  ///< local memory (stack frame, spills) per thread, bytes
};

/// Where the time of the last solve() went (chunks summed; in the pipeline the host and GPU
/// parts overlap, and so do the chunks on the GPU, so they may add up to more than the wall time).
struct CudaSolveTimings {
  double packMs = 0;    ///< host: checks and initial guesses into the pinned buffers
  double gpuMs = 0;     ///< device: upload, warm knots and kernel, which writes the results to the host (CUDA events)
  /// host: unpacking (best start per edge, physical units, trajectories) after a chunk's end:
  /// what its solve did not hide
  double unpackMs = 0;
  double waitMs = 0;    ///< host: from the start of a chunk's unpacking to its end, unpacking its finished edges
  double totalMs = 0;   ///< the whole call, from entry to return
};

/// The GPU backend. Device buffers and pinned staging buffers are kept between calls and
/// grow as needed; batches are cut into chunks (four at least, where they are big enough)
/// and pipelined over four streams.
/// Calls on one object take turns (a mutex); results are bit-identical across runs.
class CudaBackend final : public SteerBackend {
 public:
  /// Uses CUDA device `device`; throws CudaUnavailable if there is none or it fails.
  explicit CudaBackend(int device = 0);
  /// Frees device and pinned memory.
  ~CudaBackend() override;
  /// Not copyable: owns device memory.
  CudaBackend(const CudaBackend&) = delete;
  /// Not copyable: owns device memory.
  CudaBackend& operator=(const CudaBackend&) = delete;

  /// "cuda".
  const char* name() const override { return "cuda"; }
  /// Solves the batch on the GPU; same results contract as CpuSerialBackend.
  std::vector<EdgeResult> solve(Span<const EdgeQuery> edges, Span<const DubinsCar> cars,
                                const SolveOptions& opt) override;
  /// Starts solving a copy of the batch and returns at once; get() on the future waits.
  /// Initial guesses (EdgeQuery::guess) are read while solving: keep them, and the backend,
  /// alive until get() returns.
  std::future<std::vector<EdgeResult>> submit(std::vector<EdgeQuery> edges, std::vector<DubinsCar> cars,
                                              SolveOptions opt);

  /// The kernel's shape and resources for opt (intervals, precision).
  CudaKernelInfo kernelInfo(const SolveOptions& opt);
  /// Timings of the last solve() on this object.
  CudaSolveTimings lastTimings();
  /// Name of the device in use, e.g. "NVIDIA H100 80GB HBM3".
  std::string deviceName() const;
  /// Largest number of starts one chunk takes (0, the default: the starts of 1,024 edges, or
  /// one wave of resident blocks if more, at most what 128 MB of buffers hold).
  void setChunkStarts(std::size_t starts) { chunkStarts_ = starts; }
  /// Threads per block (0: dubinsBlockThreads(N), the default). For tuning only: the CPU
  /// backends order their reductions by the default, so other values agree with them only
  /// to rounding, not bit for bit. Throws std::invalid_argument outside 0, 32..256 by 32.
  void setBlockThreads(int threads);
  /// Keeps the solver's workspace in global memory (cached in L1) even where it fits in shared
  /// memory, so that registers alone bound the resident blocks. For tuning: same algorithm and
  /// layout, so results are bit-identical either way; off (the default) puts it in shared memory.
  void setGlobalWorkspace(bool on);

  /// Number of usable CUDA devices (0 without GPU or driver; never throws).
  static int deviceCount();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::mutex mutex_;
  std::size_t chunkStarts_ = 0;
  int blockThreads_ = 0;
  bool globalWorkspace_ = false;
};

}  // namespace gto
