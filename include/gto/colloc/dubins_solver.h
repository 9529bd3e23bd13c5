/// @file
/// The Dubins collocation NLP of one start on the CPU: its types (DubinsNlp, DubinsPoint,
/// DubinsSolveReport) and DubinsIpSolver, which runs the phased interior-point solver of
/// colloc/dubins_block_solver.h through the CPU block runner, with the thread count the
/// CUDA kernel uses, so that CPU and GPU run one algorithm.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "gto/colloc/block_exec.h"
#include "gto/colloc/dubins_block_solver.h"
#include "gto/colloc/dubins_edge_parts.h"
#include "gto/colloc/dubins_interval.h"
#include "gto/colloc/edge.h"
#include "gto/linalg/core.h"
#include "gto/linalg/flop_counts.h"

namespace gto {

/// One normalized NLP instance: the pair, the bound on h and the objective.
template <typename T>
struct DubinsNlp {
  int n = 0;                     ///< intervals N
  Vector<T, 3> start;            ///< start pose (normalized; x = y = 0 in practice)
  Vector<T, 3> goal;             ///< goal pose, heading on the branch to reach
  T hMin = T(0);                 ///< lower bound of the interval length
  CostKind cost = CostKind::kPathLength;  ///< objective
  /// Interval j lasts scale[j] * h (a graded mesh; the scales sum to n). Empty: uniform.
  std::vector<T> scale;
  /// Initial barrier parameter (Ipopt's mu_init): the default for a guess far from the optimum.
  T mu0 = T(0.1);
  /// Bound multipliers start on the central path, mu0 / slack (Ipopt's mu-based
  /// bound_mult_init_method), not at 1, and the controls are pushed less far inside their
  /// bounds (dubinsBoundPush): with a small mu0, for a guess near the optimum.
  bool centralStart = false;
};

/// Primal-dual point of the NLP: the solver's input (primal part) and output.
template <typename T>
struct DubinsPoint {
  std::vector<Vector<T, 4>> w;    ///< knots (x, y, theta, u), n + 1 of them
  T h = T(0);                     ///< interval length
  std::vector<Vector<T, 3>> lam;  ///< defect multipliers, one per interval
  std::vector<T> zl, zu;          ///< multipliers of u >= -1 and u <= 1, per knot
  T zh = T(0);                    ///< multiplier of h >= hMin
};

/// What a solve of one start reports.
struct DubinsSolveReport {
  EdgeStatus status = EdgeStatus::kNotSolved;  ///< why it stopped
  int iterations = 0;       ///< Newton iterations
  double objective = 0.0;   ///< f at the end (normalized)
  double primalInf = 0.0;   ///< max |c| at the end (normalized)
  double dualInf = 0.0;     ///< max |grad L| at the end
  double complInf = 0.0;    ///< max |complementarity| at the end (mu = 0)
  std::string message;      ///< reason, for failures
  /// The final knots' defects in double, where the start's solver computed them (the CUDA
  /// backend, on the device); otherwise negative, and the edge code computes them.
  DubinsDefectMax defects;
};

/// The message of a failure detail ("" for none).
inline const char* dubinsFailureMessage(DubinsFailure f) {
  switch (f) {
    case DubinsFailure::kNone: return "";
    case DubinsFailure::kNonFinite: return "non-finite iterate";
    case DubinsFailure::kRegularization: return "KKT system could not be regularized";
    case DubinsFailure::kLineSearch: return "line search failed";
    case DubinsFailure::kStationaryInfeasible:
      return "line search failed at a stationary point of the constraint violation";
  }
  return "unknown failure";
}

/// A phased solve's result as a report (double precision fields, message from the detail).
template <typename T>
DubinsSolveReport dubinsReport(const DubinsBlockResult<T>& r) {
  DubinsSolveReport rep;
  rep.status = r.status;
  rep.iterations = r.iterations;
  rep.objective = double(r.objective);
  rep.primalInf = double(r.primalInf);
  rep.dualInf = double(r.dualInf);
  rep.complInf = double(r.complInf);
  rep.message = dubinsFailureMessage(r.failure);
  return rep;
}

/// Throws std::invalid_argument unless nlp's initial barrier parameter is in (0, 1] (mu0 = 0
/// would solve without a barrier); `who` names the solver in the message.
template <typename T>
void checkDubinsMu0(const DubinsNlp<T>& nlp, const char* who) {
  if (!(nlp.mu0 > T(0) && nlp.mu0 <= T(1)))
    throw std::invalid_argument(std::string(who) + ": the initial barrier parameter mu0 must be in (0, 1]");
}

/// The phased solver's view of nlp (its mesh scale points into nlp, which must outlive it).
template <typename T>
DubinsBlockProblem<T> dubinsBlockProblem(const DubinsNlp<T>& nlp) {
  DubinsBlockProblem<T> prob;
  prob.n = nlp.n;
  prob.start = nlp.start;
  prob.goal = nlp.goal;
  prob.hMin = nlp.hMin;
  prob.cost = nlp.cost;
  prob.scale = nlp.scale.empty() ? nullptr : nlp.scale.data();
  prob.mu0 = nlp.mu0;
  prob.centralStart = nlp.centralStart;
  return prob;
}

/// Runs the phased solver on prob from the knots in wk and interval length h0 as
/// DubinsBlockSolver<T, CpuBlockExec> would, in Counted<T> arithmetic (linalg/counted.h: the
/// same roundings, so the same iterates, branches and result), adds the operations it did to
/// *tally and leaves its final point in wk. Instantiated for float and double in
/// src/dubins_flops.cpp, the one translation unit that compiles the solver for Counted<T>.
template <typename T>
DubinsBlockResult<T> dubinsCountedSolve(const CpuBlockExec& ex, const DubinsBlockProblem<T>& prob,
                                        const DubinsBlockOptions<T>& opt, const DubinsBlockWork<T>& wk, T h0,
                                        FlopCounts* tally);

/// Interior-point solver with its workspace; one object can solve many problems in turn.
template <typename T>
class DubinsIpSolver {
 public:
  /// Takes tolerances and limits from opt (floats: tolerances clamped to kFloatTolFloor).
  /// threads = 0: the kernel's block size for each N; reversed: see CpuBlockExec (tests);
  /// filterCap > 0 overrides the line-search filter's capacity (tests of a full filter).
  explicit DubinsIpSolver(const SolveOptions& opt, int threads = 0, bool reversed = false, int filterCap = 0)
      : opt_(dubinsBlockOptions<T>(opt)), threads_(threads), reversed_(reversed) {
    if (filterCap > 0) opt_.filterCap = filterCap;
  }

  /// Counts the floating-point work of every later solve into *tally (null: stop counting).
  /// A counted solve is several times slower and returns the same result bit for bit.
  void countFlops(FlopCounts* tally) { tally_ = tally; }

  /// Solves nlp from the primal guess in x (w, h; multipliers are initialized here).
  /// On return x holds the last iterate, whatever the status.
  DubinsSolveReport solve(const DubinsNlp<T>& nlp, DubinsPoint<T>& x) {
    checkDubinsMu0(nlp, "DubinsIpSolver");
    const int n = nlp.n;
    const int threads = threads_ > 0 ? threads_ : dubinsBlockThreads(n);
    DubinsBlockWork<T> wk;
    const std::size_t bytes = DubinsBlockWork<T>::layout(nullptr, n, threads, opt_.filterCap, nullptr);
    buffer_.resize(bytes / sizeof(Chunk) + 1);
    DubinsBlockWork<T>::layout(buffer_.data(), n, threads, opt_.filterCap, &wk);
    x.w.resize(n + 1);
    for (int k = 0; k <= n; ++k) wk.w[k] = x.w[k];
    const DubinsBlockProblem<T> prob = dubinsBlockProblem(nlp);
    const CpuBlockExec ex(threads, reversed_);
    DubinsBlockResult<T> res;
    if (tally_ != nullptr) {
      res = dubinsCountedSolve(ex, prob, opt_, wk, x.h, tally_);
    } else {
      DubinsBlockSolver<T, CpuBlockExec> solver(ex, prob, opt_, wk);
      res = solver.solve(x.h);
    }
    for (int k = 0; k <= n; ++k) x.w[k] = wk.w[k];
    x.h = res.h;
    x.lam.assign(wk.lam, wk.lam + n);
    x.zl.assign(wk.zl, wk.zl + n + 1);
    x.zu.assign(wk.zu, wk.zu + n + 1);
    x.zh = res.zh;
    return dubinsReport(res);
  }

 private:
  struct alignas(16) Chunk {
    unsigned char bytes[16];
  };
  DubinsBlockOptions<T> opt_;
  int threads_;
  bool reversed_;
  FlopCounts* tally_ = nullptr;
  std::vector<Chunk> buffer_;
};

}  // namespace gto
