/// @file
/// DubinsCarSpace: SE(2) for the forward-only Dubins car, with distance, interpolation and
/// collision-check resolution from our robust analytic Dubins paths (models/dubins_path.h).
/// It replaces OMPL 1.5.2's DubinsStateSpace, which aborts on ordinary pairs (OMPL-NOTES.md),
/// as the baseline space for OMPL's planners and as the base of the optimized adapter.
#pragma once

#include <array>

#include <ompl/base/spaces/SE2StateSpace.h>

#include "gto/colloc/edge.h"
#include "gto/models/dubins_path.h"

namespace gto::steer {

/// A pose (x [m], y [m], heading [rad]), the steering layer's plain state.
using Pose = std::array<double, 3>;

/// Two poses within 1e-9 rho in position and 1e-9 rad in heading (mod 2 pi): the solver's
/// "start equals goal" rule (checkEdgeQuery), so the space and the solver agree on it.
bool sameDubinsPose(const Pose& a, const Pose& b, double rho);

/// The shortest Dubins path from a to b at turning radius rho (invalid for non-finite input
/// or rho <= 0): models/dubins_path.h's dubinsShortestPath, which is exact also where the
/// goal lies on one of the start's turning circles (every sub-path of an arc).
DubinsPath<double> analyticDubinsPath(const Pose& a, const Pose& b, double rho);

/// Writes pose p into an SE(2) state of space, heading wrapped to [-pi, pi) by the SO(2)
/// component's enforceBounds, so that satisfiesBounds() and equalStates() agree with OMPL's.
void setSe2Pose(const ompl::base::SE2StateSpace& space, ompl::base::State* state, const Pose& p);

/// SE(2) with the Dubins car's metric: distance() is the analytic shortest-path length
/// (directed, not a metric), interpolate() follows that path at constant speed.
///
/// Two departures from the literal Dubins length keep it usable with OMPL:
/// - poses that sameDubinsPose() calls equal are at distance |dp| + rho |dtheta| (at most
///   2e-9 rho), not at a 2 pi rho loop: roundoff in interpolated states must not turn into
///   a full circle (the true Dubins distance is discontinuous there);
/// - getMaximumExtent() bounds the Dubins length (diagonal + (2 + 4 pi) rho: the LSL word
///   always exists, its straight part is at most d + 2 rho and each arc less than 2 pi rho),
///   so sanityChecks()' distance bound holds.
/// Non-finite states are at infinite distance; interpolating from one copies the start.
class DubinsCarSpace : public ompl::base::SE2StateSpace {
 public:
  /// Car with minimum turning radius rho [m] and speed [m/s]; throws std::invalid_argument
  /// unless both are positive and finite. Set the R^2 bounds (setBounds) before setup().
  explicit DubinsCarSpace(double rho, double speed = 1.0);

  /// The car (speed, turning radius) this space was made for.
  const DubinsCar& car() const { return car_; }
  /// Minimum turning radius [m].
  double rho() const { return car_.rho; }

  /// Pose of an SE(2) state of this space (or any SE2StateSpace).
  static Pose pose(const ompl::base::State* state);
  /// Writes pose p into state, heading wrapped to [-pi, pi) as SO2StateSpace keeps it.
  void setPose(ompl::base::State* state, const Pose& p) const;
  /// Shortest Dubins path between two states (directed: from -> to).
  DubinsPath<double> dubinsPath(const ompl::base::State* from, const ompl::base::State* to) const;

  /// Analytic Dubins length from state1 to state2 [m] (see the class comment for equal poses).
  double distance(const ompl::base::State* state1, const ompl::base::State* state2) const override;
  /// The state at fraction t of the Dubins path's length; t <= 0 and t >= 1 copy the end
  /// states exactly. state may alias from or to.
  void interpolate(const ompl::base::State* from, const ompl::base::State* to, double t,
                   ompl::base::State* state) const override;
  /// Collision-check segments from the Dubins length (OMPL 1.5's SE(2) count ignores it, so a
  /// looping edge got far too few checks): factor * ceil(length / longest valid segment).
  unsigned int validSegmentCount(const ompl::base::State* state1, const ompl::base::State* state2) const override;
  /// Upper bound on distance() between states in the bounds [m] (see the class comment).
  double getMaximumExtent() const override;

  /// False: the Dubins length is not symmetric, so there is no triangle-inequality metric.
  bool isMetricSpace() const override { return false; }
  /// False: a forward-only car's a -> b and b -> a differ.
  bool hasSymmetricDistance() const override { return false; }
  /// False: interpolating b -> a does not retrace a -> b.
  bool hasSymmetricInterpolate() const override { return false; }

 private:
  DubinsCar car_;
};

}  // namespace gto::steer
