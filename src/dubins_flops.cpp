// The floating-point work of the Dubins solver, counted: the phased solver compiled for
// Counted<T> (this translation unit only: it is the one instantiation of the solver beyond
// float and double, and the build keeps it out of every other), and the batch census
// bench_trajopt turns into FLOP rates.
#include "gto/linalg/counted.h"  // first: see its header comment

#include <algorithm>
#include <thread>
#include <vector>

#include "gto/colloc/backend.h"
#include "gto/colloc/dubins_edge.h"
#include "gto/colloc/dubins_solver.h"
#include "gto/parallel_for.h"

namespace gto {

namespace {

/// Storage for a Counted workspace, aligned as DubinsIpSolver's.
struct alignas(16) WorkChunk {
  unsigned char bytes[16];
};

}  // namespace

template <typename T>
DubinsBlockResult<T> dubinsCountedSolve(const CpuBlockExec& ex, const DubinsBlockProblem<T>& prob,
                                        const DubinsBlockOptions<T>& opt, const DubinsBlockWork<T>& wk, T h0,
                                        FlopCounts* tally) {
  using C = Counted<T>;
  const int n = prob.n;
  thread_local std::vector<WorkChunk> buffer;
  thread_local std::vector<C> scale;
  DubinsBlockWork<C> cw;
  const std::size_t bytes = DubinsBlockWork<C>::layout(nullptr, n, ex.threads(), opt.filterCap, nullptr);
  buffer.resize(bytes / sizeof(WorkChunk) + 1);
  DubinsBlockWork<C>::layout(buffer.data(), n, ex.threads(), opt.filterCap, &cw);
  for (int k = 0; k <= n; ++k) cw.w[k] = wk.w[k].template cast<C>();

  DubinsBlockProblem<C> cp;
  cp.n = n;
  cp.start = prob.start.template cast<C>();
  cp.goal = prob.goal.template cast<C>();
  cp.hMin = C::raw(prob.hMin);
  cp.cost = prob.cost;
  if (prob.scale != nullptr) {
    scale.resize(std::size_t(n));
    for (int j = 0; j < n; ++j) scale[std::size_t(j)] = C::raw(prob.scale[j]);
    cp.scale = scale.data();
  }
  cp.mu0 = C::raw(prob.mu0);
  cp.centralStart = prob.centralStart;

  DubinsBlockOptions<C> co;
  co.tol = C::raw(opt.tol);
  co.primalTol = C::raw(opt.primalTol);
  co.dualTol = C::raw(opt.dualTol);
  co.complTol = C::raw(opt.complTol);
  co.acceptDualTol = C::raw(opt.acceptDualTol);
  co.maxIterations = opt.maxIterations;
  co.filterCap = opt.filterCap;
  // The copy above names every field: one added to DubinsBlockOptions must be added there, or
  // the counted solve would run with its default and part from the plain one.
  static_assert(sizeof(DubinsBlockOptions<T>) == 5 * sizeof(T) + 2 * sizeof(int),
                "DubinsBlockOptions has a field that dubinsCountedSolve does not copy");

  const FlopCounts before = flopTally();
  DubinsBlockSolver<C, CpuBlockExec> solver(ex, cp, co, cw);
  const DubinsBlockResult<C> cr = solver.solve(C::raw(h0));
  *tally += flopTally() - before;

  for (int k = 0; k <= n; ++k) wk.w[k] = cw.w[k].template cast<T>();
  for (int j = 0; j < n; ++j) wk.lam[j] = cw.lam[j].template cast<T>();
  for (int k = 0; k <= n; ++k) {
    wk.zl[k] = cw.zl[k].value();
    wk.zu[k] = cw.zu[k].value();
  }
  DubinsBlockResult<T> r;
  r.status = cr.status;
  r.failure = cr.failure;
  r.iterations = cr.iterations;
  r.objective = cr.objective.value();
  r.primalInf = cr.primalInf.value();
  r.dualInf = cr.dualInf.value();
  r.complInf = cr.complInf.value();
  r.h = cr.h.value();
  r.zh = cr.zh.value();
  return r;
}

template DubinsBlockResult<float> dubinsCountedSolve<float>(const CpuBlockExec&, const DubinsBlockProblem<float>&,
                                                            const DubinsBlockOptions<float>&,
                                                            const DubinsBlockWork<float>&, float, FlopCounts*);
template DubinsBlockResult<double> dubinsCountedSolve<double>(const CpuBlockExec&, const DubinsBlockProblem<double>&,
                                                              const DubinsBlockOptions<double>&,
                                                              const DubinsBlockWork<double>&, double, FlopCounts*);

namespace {

template <typename T>
void countRange(Span<const EdgeQuery> edges, Span<const DubinsCar> cars, const SolveOptions& opt, std::size_t begin,
                std::size_t end, FlopCensus* out, FlopCounts* tally) {
  DubinsIpSolver<T> solver(opt);
  solver.countFlops(tally);
  for (std::size_t i = begin; i < end; ++i) out->results[i] = solveDubinsEdge<T>(edges[i], cars, opt, solver);
}

}  // namespace

FlopCensus countDubinsFlops(Span<const EdgeQuery> edges, Span<const DubinsCar> cars, const SolveOptions& opt) {
  validateBatch(cars, opt);
  FlopCensus census;
  census.results.resize(edges.size());
  const std::size_t workers =
      std::max<std::size_t>(1, std::min<std::size_t>(std::thread::hardware_concurrency(), edges.size()));
  std::vector<FlopCounts> tallies(workers);
  parallelFor(0, workers, 1, [&](std::size_t w) {
    const std::size_t begin = w * edges.size() / workers, end = (w + 1) * edges.size() / workers;
    if (opt.precision == Precision::kFloat)
      countRange<float>(edges, cars, opt, begin, end, &census, &tallies[w]);
    else
      countRange<double>(edges, cars, opt, begin, end, &census, &tallies[w]);
  });
  for (const FlopCounts& t : tallies) census.counts += t;
  for (const EdgeResult& r : census.results) census.iterations += r.totalIterations;
  return census;
}

}  // namespace gto
