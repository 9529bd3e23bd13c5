/// @file
/// What a planner sends to a steering backend (EdgeQuery) and what it gets back
/// (EdgeResult), with the solver's options. Host types: vectors are fine here; the
/// kernels see flat arrays derived from them.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace gto {

/// Why the solve of one edge stopped.
enum class EdgeStatus : std::uint8_t {
  /// Primal, dual and complementarity tolerances met, and the overall error within tol (or
  /// within 1000 tol where no step can improve the iterate: Ipopt's acceptable level).
  kConverged = 0,
  kLocallyInfeasible,    ///< stuck at a point that minimizes the constraint violation
  kMaxIterations,        ///< iteration limit reached first
  kNumericalFailure,     ///< non-finite values, failed factorization or line search
  kBadInput,             ///< the query itself is invalid (message in EdgeResult::message)
  kNotSolved,            ///< not attempted (e.g. a batch cancelled before this edge)
};

/// Lower-case name of a status, as written by the command-line tools ("converged", ...).
const char* edgeStatusName(EdgeStatus s);

/// Objective of the transcription.
enum class CostKind : std::uint8_t {
  kPathLength = 0,  ///< v * t_f (exact path length of the car)
  kChordLength,     ///< sum of knot-to-knot distances (the seed's Eq. 14)
};

/// Dubins car parameters: fixed forward speed and minimum turning radius.
struct DubinsCar {
  double speed = 1.0;  ///< forward speed v [m/s], > 0
  double rho = 1.0;    ///< minimum turning radius [m], > 0; turn rate |u| <= v / rho
};

/// A trajectory at the knots: the collocation splines are evaluated from these.
struct Trajectory {
  std::vector<std::array<double, 3>> states;  ///< (x [m], y [m], theta [rad]) per knot
  std::vector<double> controls;               ///< turn rate u [rad/s] per knot
  std::vector<double> times;                  ///< knot times [s], times[0] = 0
  double speed = 1.0;                         ///< forward speed the splines use [m/s]

  /// Number of intervals (knots - 1); 0 if empty.
  int intervals() const { return states.empty() ? 0 : static_cast<int>(states.size()) - 1; }
  /// State along the splines at time t [s] (clamped to [0, t_f]): Hermite position and the
  /// heading of the linear turn rate, as the transcription defines them.
  std::array<double, 3> stateAt(double t) const;
  /// Turn rate at time t (linear between knots, clamped to [0, t_f]).
  double controlAt(double t) const;
};

/// One edge: start and goal pose, which car, optional user initial guess.
struct EdgeQuery {
  std::array<double, 3> start{};  ///< (x [m], y [m], theta [rad])
  std::array<double, 3> goal{};   ///< (x [m], y [m], theta [rad])
  std::uint32_t car = 0;          ///< index into the batch's car table
  /// Optional initial guess (any number of knots; resampled to the solver's N), used as
  /// the only start when given. Not owned; must outlive the solve.
  const Trajectory* guess = nullptr;
};

/// The answer for one edge.
struct EdgeResult {
  EdgeStatus status = EdgeStatus::kNotSolved;  ///< why the solver stopped
  double cost = 0.0;                 ///< objective [m] (path length, or chord length)
  double tf = 0.0;                   ///< final time [s]
  double maxDefect = 0.0;            ///< largest |defect| (h-scaled midpoint defects: m, rad)
  double maxBoundViolation = 0.0;    ///< largest max(0, |u| - v / rho) at the knots [rad/s]
  int iterations = 0;                ///< Newton iterations of the start that was kept
  int totalIterations = 0;           ///< Newton iterations over all starts
  int start = -1;                    ///< index of the start that was kept
  int startsConverged = 0;           ///< how many starts converged
  Trajectory trajectory;             ///< the knots (empty unless converged or iterated)
  std::string message;               ///< what was wrong, for kBadInput and failures
};

/// Arithmetic the solver runs in.
enum class Precision : std::uint8_t {
  kDouble = 0,  ///< double precision (the accuracy targets hold here)
  kFloat,       ///< single precision (tolerances clamped to kFloatTolFloor)
};

/// Options of the collocation solver.
struct SolveOptions {
  Precision precision = Precision::kDouble;  ///< arithmetic
  int intervals = 64;               ///< N, 2 .. kMaxIntervals
  /// Per-interval durations Delta t_j = f_j / sum(f) * t_f (a graded mesh, e.g. finer
  /// where the car turns); N positive entries, or empty for the uniform t_f / N. t_f stays
  /// the one free time variable.
  std::vector<double> intervalFractions;
  CostKind cost = CostKind::kPathLength;  ///< objective
  /// K generic initial guesses per edge (1 .. kMaxStarts; 0 allowed with dubinsWarmStart),
  /// the best converged one kept.
  int starts = 7;
  /// Add the analytic Dubins path as one more start. With starts = 0 it is the only start:
  /// ~12 iterations per edge at N = 32 instead of ~100 over seven generic starts, at the
  /// same optimum on the pairs measured (docs/benchmarks.md), but no fallback when it fails.
  bool dubinsWarmStart = false;
  int maxIterations = 200;          ///< Newton iterations per start
  /// Tolerances on the normalized problem (lengths in units of rho): overall (scaled as
  /// Ipopt does), primal feasibility, dual feasibility, complementarity. Floats are
  /// clamped to at least kFloatTolFloor. The overall 1e-9 (not Ipopt's 1e-8) puts the
  /// final complementarity so low that costs are determined to about 1e-12: at 1e-8 runs
  /// that differ only in rounding (CPU and GPU) stop one iteration apart, 1e-8 apart in cost.
  double tol = 1e-9;
  double primalTol = 1e-9;  ///< max |defect| / rho
  double dualTol = 1e-6;    ///< max |gradient of the Lagrangian| (unscaled)
  double complTol = 1e-6;   ///< max |complementarity|
};

/// Largest number of intervals a solve accepts.
constexpr int kMaxIntervals = 4096;
/// Largest number of multi-start guesses (the patterns of colloc/initial_guess.h).
constexpr int kMaxStarts = 7;
/// Smallest tolerance honoured in single precision (normalized units).
constexpr double kFloatTolFloor = 1e-4;
/// Initial barrier parameter of the Dubins warm start (its bound multipliers start on the
/// central path): its guess is near the optimum, where Ipopt's 0.1 would first move it away.
constexpr double kDubinsWarmStartMu0 = 1e-4;

/// Throws std::invalid_argument if options are unusable for a whole batch (N, starts,
/// iteration limit, tolerances); edge-level problems become per-edge statuses instead.
void validateSolveOptions(const SolveOptions& opt);

}  // namespace gto
