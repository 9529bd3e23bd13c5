/// @file
/// Ipopt as a steering backend: the cross-check and benchmark baseline of our own
/// interior-point solver. It solves the identical NLP (dubins_solver.h: same variables,
/// defects, objective, bounds and fixed end poses) from the identical starts
/// (solveDubinsEdgeWith), so statuses and costs can be compared edge by edge.
///
/// Built only with Ipopt (CMake option GTO_IPOPT; GTO_HAVE_IPOPT is then defined). This
/// header does not include Ipopt's: its application and problem live in the .cpp.
/// Double precision only; one backend object is used from one thread at a time.
#pragma once

#include <memory>
#include <vector>

#include "gto/colloc/backend.h"
#include "gto/colloc/dubins_solver.h"
#include "gto/colloc/edge.h"
#include "gto/span.h"

namespace gto {

/// Every start of every edge solved by Ipopt 3.11+ (exact Hessian, MUMPS, monotone mu).
class IpoptBackend final : public SteerBackend {
 public:
  /// Creates and initializes the IpoptApplication that every solve reuses.
  /// Throws std::runtime_error if Ipopt cannot be initialized.
  IpoptBackend();
  ~IpoptBackend() override;
  IpoptBackend(const IpoptBackend&) = delete;
  IpoptBackend& operator=(const IpoptBackend&) = delete;

  /// "ipopt".
  const char* name() const override { return "ipopt"; }

  /// Solves the batch in order (as CpuSerialBackend, with Ipopt per start). Throws
  /// std::invalid_argument for bad options, an empty car table or Precision::kFloat.
  std::vector<EdgeResult> solve(Span<const EdgeQuery> edges, Span<const DubinsCar> cars,
                                const SolveOptions& opt) override;

  /// One start: solves nlp with Ipopt from the primal point in x (w, h) with the
  /// tolerances and iteration limit of opt, and leaves Ipopt's final point (and its
  /// multipliers, in DubinsIpSolver's sign convention) in x. The StartSolver of solve().
  DubinsSolveReport solveStart(const DubinsNlp<double>& nlp, DubinsPoint<double>& x, const SolveOptions& opt);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gto
