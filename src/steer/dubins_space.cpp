// DubinsCarSpace: OMPL's SE(2) with our analytic Dubins paths in place of OMPL's aborting ones.
#include "gto/steer/dubins_space.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SO2StateSpace.h>

namespace gto::steer {

namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;

using V3 = Vector<double, 3>;

V3 toVector(const Pose& p) { return V3(p[0], p[1], p[2]); }

bool finitePose(const Pose& p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

}  // namespace

bool sameDubinsPose(const Pose& a, const Pose& b, double rho) {
  // Same thresholds as checkEdgeQuery's "start equals goal".
  return std::hypot(b[0] - a[0], b[1] - a[1]) <= 1e-9 * rho && std::abs(std::remainder(b[2] - a[2], kTwoPi)) <= 1e-9;
}

DubinsPath<double> analyticDubinsPath(const Pose& a, const Pose& b, double rho) {
  // dubinsShortestPath itself repairs the ill-conditioned pairs (goal on a turning circle of
  // the start, very short straight parts); the checks only spell out the contract here.
  DubinsPath<double> invalid;
  invalid.rho = rho;
  if (!finitePose(a) || !finitePose(b) || !(rho > 0) || !std::isfinite(rho)) return invalid;
  return dubinsShortestPath(toVector(a), toVector(b), rho);
}

DubinsCarSpace::DubinsCarSpace(double rho, double speed) {
  if (!(rho > 0) || !std::isfinite(rho))
    throw std::invalid_argument("DubinsCarSpace: turning radius must be positive and finite (got " +
                                std::to_string(rho) + ")");
  if (!(speed > 0) || !std::isfinite(speed))
    throw std::invalid_argument("DubinsCarSpace: speed must be positive and finite (got " + std::to_string(speed) +
                                ")");
  car_.rho = rho;
  car_.speed = speed;
  setName("DubinsCar" + getName());
}

Pose DubinsCarSpace::pose(const ompl::base::State* state) {
  const auto* s = state->as<ompl::base::SE2StateSpace::StateType>();
  return {s->getX(), s->getY(), s->getYaw()};
}

void setSe2Pose(const ompl::base::SE2StateSpace& space, ompl::base::State* state, const Pose& p) {
  auto* s = state->as<ompl::base::SE2StateSpace::StateType>();
  s->setXY(p[0], p[1]);
  s->setYaw(p[2]);
  space.as<ompl::base::SO2StateSpace>(1)->enforceBounds(s->as<ompl::base::SO2StateSpace::StateType>(1));
}

void DubinsCarSpace::setPose(ompl::base::State* state, const Pose& p) const { setSe2Pose(*this, state, p); }

DubinsPath<double> DubinsCarSpace::dubinsPath(const ompl::base::State* from, const ompl::base::State* to) const {
  return analyticDubinsPath(pose(from), pose(to), car_.rho);
}

double DubinsCarSpace::distance(const ompl::base::State* state1, const ompl::base::State* state2) const {
  const Pose a = pose(state1), b = pose(state2);
  if (!finitePose(a) || !finitePose(b)) return std::numeric_limits<double>::infinity();
  if (sameDubinsPose(a, b, car_.rho))
    return std::hypot(b[0] - a[0], b[1] - a[1]) + car_.rho * std::abs(std::remainder(b[2] - a[2], kTwoPi));
  const DubinsPath<double> p = analyticDubinsPath(a, b, car_.rho);
  // dubinsShortestPath is valid for every finite pair (LSL always exists); the check only
  // keeps a future change from returning garbage here.
  return p.valid ? p.length() : std::numeric_limits<double>::infinity();
}

void DubinsCarSpace::interpolate(const ompl::base::State* from, const ompl::base::State* to, double t,
                                 ompl::base::State* state) const {
  // Read both ends first: state may be from or to.
  const Pose a = pose(from), b = pose(to);
  if (!(t > 0)) {  // also NaN
    if (state != from) copyState(state, from);
    return;
  }
  if (t >= 1) {
    if (state != to) copyState(state, to);
    return;
  }
  if (!finitePose(a) || !finitePose(b) || sameDubinsPose(a, b, car_.rho)) {
    if (state != from) copyState(state, from);
    return;
  }
  const DubinsPath<double> p = analyticDubinsPath(a, b, car_.rho);
  if (!p.valid) {
    if (state != from) copyState(state, from);
    return;
  }
  const V3 q = dubinsPoseAt(p, toVector(a), t * p.length());
  setPose(state, {q[0], q[1], q[2]});
}

unsigned int DubinsCarSpace::validSegmentCount(const ompl::base::State* state1,
                                               const ompl::base::State* state2) const {
  const unsigned int factor = getValidSegmentCountFactor();
  const double len = distance(state1, state2), seg = getLongestValidSegmentLength();
  if (!std::isfinite(len) || !(seg > 0)) return factor;
  // Capped so that the product cannot overflow (a 1e9-segment edge is a caller's error anyway).
  const double cap = static_cast<double>(std::numeric_limits<unsigned int>::max() / factor);
  const double n = std::clamp(std::ceil(len / seg), 1.0, cap);
  return factor * static_cast<unsigned int>(n);
}

double DubinsCarSpace::getMaximumExtent() const {
  const ompl::base::RealVectorBounds& b = getBounds();
  double diag2 = 0;
  for (std::size_t i = 0; i < b.low.size(); ++i) diag2 += (b.high[i] - b.low[i]) * (b.high[i] - b.low[i]);
  return std::sqrt(diag2) + (2.0 + 2.0 * kTwoPi) * car_.rho;
}

}  // namespace gto::steer
