/// @file
/// The batch interface every steering backend implements, and the two CPU backends:
/// CpuSerial (the reference) and CpuParallel (a thread pool; results bit-identical).
#pragma once

#include <condition_variable>
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "gto/colloc/edge.h"
#include "gto/linalg/flop_counts.h"
#include "gto/span.h"

namespace gto {

/// The batch-level checks every backend makes before solving: validateSolveOptions and a
/// non-empty car table; throws std::invalid_argument.
void validateBatch(Span<const DubinsCar> cars, const SolveOptions& opt);

/// The floating-point work of a batch (countDubinsFlops).
struct FlopCensus {
  FlopCounts counts;                ///< operations of every start's solve, summed
  long long iterations = 0;         ///< Newton iterations of every start, summed
  std::vector<EdgeResult> results;  ///< the edges' results, bit-identical to CpuSerial's
};

/// Solves edges as CpuSerial does (on all cores; each edge on one thread) with every start's
/// solver counting its arithmetic (DubinsIpSolver::countFlops): the work the CUDA kernel does
/// for the same batch, whose results are the same. Throws as validateBatch.
FlopCensus countDubinsFlops(Span<const EdgeQuery> edges, Span<const DubinsCar> cars, const SolveOptions& opt);

/// A batch solver of Dubins edges.
class SteerBackend {
 public:
  virtual ~SteerBackend() = default;
  /// Short name ("serial", "parallel", "cuda", "ipopt").
  virtual const char* name() const = 0;
  /// Solves every edge; result i belongs to edges[i]. Throws std::invalid_argument for
  /// batch-level errors (options, empty car table); bad edges get kBadInput instead.
  virtual std::vector<EdgeResult> solve(Span<const EdgeQuery> edges, Span<const DubinsCar> cars,
                                        const SolveOptions& opt) = 0;
};

/// One edge after another on the calling thread: the reference every backend must match.
class CpuSerialBackend final : public SteerBackend {
 public:
  /// "serial".
  const char* name() const override { return "serial"; }
  /// Solves the batch in order.
  std::vector<EdgeResult> solve(Span<const EdgeQuery> edges, Span<const DubinsCar> cars,
                                const SolveOptions& opt) override;
};

/// All cores: a persistent pool of worker threads taking edges from a shared counter.
/// Each edge is solved exactly as CpuSerial solves it, so results are bit-identical.
class CpuParallelBackend final : public SteerBackend {
 public:
  /// threads = 0: std::thread::hardware_concurrency().
  explicit CpuParallelBackend(unsigned threads = 0);
  /// Stops and joins the workers.
  ~CpuParallelBackend() override;
  /// Not copyable: owns threads.
  CpuParallelBackend(const CpuParallelBackend&) = delete;
  /// Not copyable: owns threads.
  CpuParallelBackend& operator=(const CpuParallelBackend&) = delete;
  /// "parallel".
  const char* name() const override { return "parallel"; }
  /// Number of worker threads (the calling thread works too).
  unsigned threads() const { return static_cast<unsigned>(workers_.size()) + 1; }
  /// Solves the batch on all threads; concurrent calls on one object take turns.
  std::vector<EdgeResult> solve(Span<const EdgeQuery> edges, Span<const DubinsCar> cars,
                                const SolveOptions& opt) override;

 private:
  void workerLoop();
  void runJob(const std::function<void(unsigned)>& job);

  std::vector<std::thread> workers_;
  std::mutex solveMutex_;  ///< one batch at a time: the pool has one job slot
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(unsigned)>* job_ = nullptr;
  unsigned generation_ = 0, busy_ = 0;
  bool stop_ = false;
};

}  // namespace gto
