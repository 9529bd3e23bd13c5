/// @file
/// The adapter that lets stock OMPL planners (RRT*, PRM*, ...) steer with BatchSteer pair by
/// pair, unmodified: a state space whose interpolate() follows the optimized trajectory, a
/// MotionValidator that accepts a motion only if its optimized edge is certified, and an
/// OptimizationObjective whose motion cost is the optimized edge cost.
///
/// Where the optimized cost goes. OMPL gives geometric planners no single steering hook
/// (OMPL-NOTES.md): distance() drives the nearest-neighbour searches, which evaluate it
/// against many roadmap or tree states per sample (linearly for a non-metric space: OMPL then
/// picks NearestNeighborsSqrtApprox), so an optimized distance would cost a collocation solve
/// (about a millisecond on one core at N = 16) per state per query, and nearly all of those
/// edges are never used. So OptimizedDubinsSpace keeps distance() the analytic Dubins length
/// (the continuous problem's optimum, which the optimized cost matches up to the
/// transcription's error) and OptimizedCostObjective::motionCost carries the optimized cost:
/// planners call it only for the candidate edges they connect, and each answer is cached.
///
/// Direction. The car drives forward only, so a -> b and b -> a are different edges. RRT*
/// asks for the direction it will use (its edges run parent -> child); PRM and PRM* keep an
/// undirected roadmap and may return a path that drives an edge the other way. With
/// EdgeDirection::kBoth the validator accepts a motion only if both directions are certified
/// and the objective charges the larger of the two costs, so every roadmap edge is usable
/// either way and path costs are upper bounds; with kAsAsked (for directed planners) exactly
/// the direction asked is checked and charged.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <utility>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/SpaceInformation.h>

#include "gto/steer/batch_steer.h"
#include "gto/steer/dubins_space.h"

namespace gto::steer {

/// Which directions of a motion the validator and the objective consider.
enum class EdgeDirection : std::uint8_t {
  kAsAsked = 0,  ///< only s1 -> s2 (directed planners: RRT*, ours)
  kBoth,         ///< s1 -> s2 and s2 -> s1 (undirected roadmaps: PRM, PRM*)
};

/// The optimized edge from -> to (BatchSteer's cache first). Never throws: a batch-wide
/// failure (e.g. a CUDA error) is logged with OMPL_ERROR and returned as an uncertified edge
/// with kNumericalFailure and the message.
SteerEdge steerStates(BatchSteer& steer, const ompl::base::State* from, const ompl::base::State* to);

/// DubinsCarSpace whose interpolate() follows the optimized trajectory; distance() stays the
/// analytic Dubins length (see the file comment for why). Its sanityChecks() would solve
/// thousands of edges and its continued-interpolation check cannot hold exactly (a re-solved
/// half edge is a new discretization); the DubinsCarSpace base is the one that passes them.
class OptimizedDubinsSpace : public DubinsCarSpace {
 public:
  /// Space for steer's car; throws std::invalid_argument if steer is null.
  explicit OptimizedDubinsSpace(std::shared_ptr<BatchSteer> steer);

  /// The steering entry point (shared with the validator and the objective).
  const std::shared_ptr<BatchSteer>& steer() const { return steer_; }
  /// The optimized edge from -> to (cached; see steerStates).
  SteerEdge edge(const ompl::base::State* from, const ompl::base::State* to) const;

  /// The state at time t * t_f of the certified optimized trajectory from -> to; for an
  /// uncertified edge (not converged, outside tolerances or colliding), the analytic Dubins
  /// path instead (DubinsCarSpace::interpolate), since interpolate() cannot fail and the
  /// validator rejects that motion anyway. t <= 0 and t >= 1 copy the end states exactly;
  /// state may alias from or to.
  void interpolate(const ompl::base::State* from, const ompl::base::State* to, double t,
                   ompl::base::State* state) const override;

 private:
  std::shared_ptr<BatchSteer> steer_;
};

/// Accepts a motion only if its optimized edge is certified (converged, within tolerances,
/// collision-free densely along the spline) and the end state is valid by si's checker;
/// with kBoth, both directions must be certified. Thread-safe. It does not update OMPL's
/// plain (non-atomic) valid/invalid counters; see motionsChecked() and motionsAccepted().
class OptimizedMotionValidator : public ompl::base::MotionValidator {
 public:
  /// Validator for si (an SE(2) space; a DubinsCarSpace must have steer's turning radius);
  /// throws std::invalid_argument otherwise or if steer is null.
  OptimizedMotionValidator(const ompl::base::SpaceInformationPtr& si, std::shared_ptr<BatchSteer> steer,
                           EdgeDirection direction = EdgeDirection::kAsAsked);

  /// True if the motion s1 -> s2 (and s2 -> s1 with kBoth) is certified and s2 is valid.
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override;
  /// As above; when false, lastValid gets a state L on the optimized trajectory s1 -> s2
  /// (a knot before the first collision) and its time fraction, but only if the motion
  /// s1 -> L passes this validator itself (it is steered and certified anew); otherwise
  /// s1 and 0. lastValid.first may be null, or s2 (OMPL's randomBounceMotion passes s2).
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                   std::pair<ompl::base::State*, double>& lastValid) const override;

  /// The directions checked.
  EdgeDirection direction() const { return direction_; }
  /// Number of checkMotion calls so far.
  std::uint64_t motionsChecked() const { return checked_.load(); }
  /// Number of them that returned true.
  std::uint64_t motionsAccepted() const { return accepted_.load(); }

 private:
  bool acceptsPoses(const Pose& a, const Pose& b) const;
  bool lastValidOnEdge(const Pose& a, const Pose& b, Pose* last, double* fraction) const;

  std::shared_ptr<BatchSteer> steer_;
  EdgeDirection direction_;
  mutable std::atomic<std::uint64_t> checked_{0}, accepted_{0};
};

/// Path cost = sum of optimized edge costs [m] (the car's path length v t_f): motionCost is
/// the certified edge's cost, infinite for an uncertified edge (so no planner prefers one it
/// cannot use); with kBoth, the larger of the two directions' costs (and isSymmetric()).
/// motionCostHeuristic is the analytic Dubins length, a lower bound up to the transcription's
/// error. The cost threshold is OMPL's default (0: never satisfied, so optimizing planners use
/// all their time); setCostThreshold() makes them stop at a good enough cost.
class OptimizedCostObjective : public ompl::base::OptimizationObjective {
 public:
  /// Objective for si (an SE(2) space; same checks as OptimizedMotionValidator).
  OptimizedCostObjective(const ompl::base::SpaceInformationPtr& si, std::shared_ptr<BatchSteer> steer,
                         EdgeDirection direction = EdgeDirection::kAsAsked);

  /// Zero: all cost is in the motions.
  ompl::base::Cost stateCost(const ompl::base::State* s) const override;
  /// The optimized edge cost [m] (see the class comment); zero between equal poses.
  ompl::base::Cost motionCost(const ompl::base::State* s1, const ompl::base::State* s2) const override;
  /// Analytic Dubins length s1 -> s2 [m]: no solve.
  ompl::base::Cost motionCostHeuristic(const ompl::base::State* s1, const ompl::base::State* s2) const override;
  /// True with kBoth (the cost is the larger of the two directions'), else false.
  bool isSymmetric() const override { return direction_ == EdgeDirection::kBoth; }
  /// The directions charged.
  EdgeDirection direction() const { return direction_; }

 private:
  std::shared_ptr<BatchSteer> steer_;
  EdgeDirection direction_;
};

}  // namespace gto::steer
