// CPU backends. Every edge is solved by solveDubinsEdge with a solver object owned by the
// thread, so the parallel backend does exactly the serial backend's arithmetic per edge.
#include <algorithm>
#include <atomic>
#include <stdexcept>

#include "gto/colloc/backend.h"
#include "gto/colloc/dubins_edge.h"

namespace gto {

void validateBatch(Span<const DubinsCar> cars, const SolveOptions& opt) {
  validateSolveOptions(opt);
  if (cars.empty()) throw std::invalid_argument("the car table is empty");
}

namespace {

/// Solves edges [begin, end) into out with a solver of the requested precision.
template <typename T>
void solveRange(Span<const EdgeQuery> edges, Span<const DubinsCar> cars, const SolveOptions& opt,
                DubinsIpSolver<T>& solver, std::size_t begin, std::size_t end, EdgeResult* out) {
  for (std::size_t i = begin; i < end; ++i) out[i] = solveDubinsEdge<T>(edges[i], cars, opt, solver);
}

}  // namespace

std::vector<EdgeResult> CpuSerialBackend::solve(Span<const EdgeQuery> edges, Span<const DubinsCar> cars,
                                                const SolveOptions& opt) {
  validateBatch(cars, opt);
  std::vector<EdgeResult> out(edges.size());
  if (opt.precision == Precision::kFloat) {
    DubinsIpSolver<float> solver(opt);
    solveRange(edges, cars, opt, solver, 0, edges.size(), out.data());
  } else {
    DubinsIpSolver<double> solver(opt);
    solveRange(edges, cars, opt, solver, 0, edges.size(), out.data());
  }
  return out;
}

CpuParallelBackend::CpuParallelBackend(unsigned threads) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  workers_.reserve(threads - 1);
  for (unsigned t = 1; t < threads; ++t) workers_.emplace_back([this] { workerLoop(); });
}

CpuParallelBackend::~CpuParallelBackend() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& w : workers_) w.join();
}

void CpuParallelBackend::workerLoop() {
  unsigned seen = 0;
  for (;;) {
    const std::function<void(unsigned)>* job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      job = job_;
    }
    (*job)(seen);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (--busy_ == 0) done_.notify_one();
    }
  }
}

void CpuParallelBackend::runJob(const std::function<void(unsigned)>& job) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = &job;
    busy_ = static_cast<unsigned>(workers_.size());
    ++generation_;
  }
  wake_.notify_all();
  job(0);
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [&] { return busy_ == 0; });
  job_ = nullptr;
}

std::vector<EdgeResult> CpuParallelBackend::solve(Span<const EdgeQuery> edges, Span<const DubinsCar> cars,
                                                  const SolveOptions& opt) {
  validateBatch(cars, opt);
  std::vector<EdgeResult> out(edges.size());
  if (edges.empty()) return out;
  const std::lock_guard<std::mutex> turn(solveMutex_);
  // Small chunks from a shared counter: edges differ a lot in cost (iterations, starts).
  std::atomic<std::size_t> next{0};
  const std::size_t chunk = 4;
  const std::function<void(unsigned)> job = [&](unsigned) {
    DubinsIpSolver<double> solverD(opt);
    DubinsIpSolver<float> solverF(opt);
    for (;;) {
      const std::size_t begin = next.fetch_add(chunk);
      if (begin >= edges.size()) return;
      const std::size_t end = std::min(edges.size(), begin + chunk);
      if (opt.precision == Precision::kFloat)
        solveRange(edges, cars, opt, solverF, begin, end, out.data());
      else
        solveRange(edges, cars, opt, solverD, begin, end, out.data());
    }
  };
  runJob(job);
  return out;
}

}  // namespace gto
