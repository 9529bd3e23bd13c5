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
/// A repaired candidate must end this close to the goal, relative to rho + distance.
constexpr double kEndTol = 1e-9;
/// Segments this close below 2 pi [rad] are also tried as 0: a loop made by roundoff
/// (dubinsShortestPath's own guard is 64 ulps, but atan2 of a short straight part errs
/// more). A true segment of 2 pi - 1e-6 set to 0 misses the goal by ~1e-6 rho: rejected.
constexpr double kLoopSnap = 1e-6;
/// How candidates are ranked: length + kErrorWeight * end error (both in units of rho), so
/// that between near-equal lengths the path that really ends at the goal wins.
constexpr double kErrorWeight = 1e3;

using V3 = Vector<double, 3>;

V3 toVector(const Pose& p) { return V3(p[0], p[1], p[2]); }

bool finitePose(const Pose& p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

}  // namespace

bool sameDubinsPose(const Pose& a, const Pose& b, double rho) {
  // Same thresholds as checkEdgeQuery's "start equals goal".
  return std::hypot(b[0] - a[0], b[1] - a[1]) <= 1e-9 * rho && std::abs(std::remainder(b[2] - a[2], kTwoPi)) <= 1e-9;
}

DubinsPath<double> analyticDubinsPath(const Pose& a, const Pose& b, double rho) {
  DubinsPath<double> best;
  best.rho = rho;
  if (!finitePose(a) || !finitePose(b) || !(rho > 0) || !std::isfinite(rho)) return best;
  // dubinsShortestPath's loop, word for word (same normalization, order and ties: on
  // generic pairs the result is identical), collecting repair candidates on the way.
  //
  // Its formulas are ill-conditioned when the goal lies on one of the start's turning
  // circles (every sub-path of an arc, so every state interpolate() makes on one): LSL's
  // straight part is 0 and its split between the two arcs arbitrary (atan2(0, 0)), LSR's
  // straight part is sqrt(roundoff) ~ 1e-8, and a segment that should be 0 comes out as
  // 2 pi - tiny: a spurious full loop; a short straight part makes atan2 err the same way.
  // Candidates without that defect, kept only if they end at the goal (kEndTol) and rank
  // better (kErrorWeight): the single left and right arcs (only possible for d <= 2 rho),
  // and each word with its near-2-pi segments set to 0.
  const double dx = b[0] - a[0], dy = b[1] - a[1];
  const double d = std::sqrt(dx * dx + dy * dy) / rho, phi = std::atan2(dy, dx);  // not hypot: its bits
  const double alpha = detail::mod2pi(a[2] - phi), beta = detail::mod2pi(b[2] - phi);
  struct Candidate {
    DubinsWord word;
    double seg[3];
  };
  Candidate repairs[kDubinsWordCount + 2];
  int repairCount = 0;
  double bestLen = 0;
  for (int k = 0; k < kDubinsWordCount; ++k) {
    const DubinsWord w = static_cast<DubinsWord>(k);
    double seg[3];
    if (!dubinsWordSegments(w, d, alpha, beta, seg)) continue;
    const double len = seg[0] + seg[1] + seg[2];
    if (!best.valid || len < bestLen) {
      best.valid = true;
      best.word = w;
      for (int j = 0; j < 3; ++j) best.seg[j] = seg[j];
      bestLen = len;
    }
    Candidate c{w, {seg[0], seg[1], seg[2]}};
    bool snapped = false;
    for (double& sj : c.seg)
      if (sj > kTwoPi - kLoopSnap) {
        sj = 0;
        snapped = true;
      }
    if (snapped) repairs[repairCount++] = c;
  }
  if (d <= 2.0 + 1e-6) {  // a single arc's chord is at most its diameter
    repairs[repairCount++] = Candidate{DubinsWord::kLSL, {detail::mod2pi(b[2] - a[2]), 0, 0}};
    repairs[repairCount++] = Candidate{DubinsWord::kRSR, {detail::mod2pi(a[2] - b[2]), 0, 0}};
  }
  if (!best.valid) return best;  // (LSL always exists; kept for safety)
  const V3 va = toVector(a);
  const double tolEnd = kEndTol * (rho + std::hypot(dx, dy));
  // End error [m]: how far the path really ends from b.
  auto endError = [&](const DubinsPath<double>& p) {
    const V3 q = dubinsPoseAt(p, va, p.length());
    return std::hypot(q[0] - b[0], q[1] - b[1]) + rho * std::abs(std::remainder(q[2] - b[2], kTwoPi));
  };
  // Ranking by length plus weighted end error: a spurious loop costs 2 pi and loses; in a
  // near-tie (an ill-conditioned word ~1e-8 off the goal against an exact single arc, or a
  // snapped word that ends 1e-8 off against an exact plain one) the accurate path wins, so
  // sub-paths of one path come out the same however they are cut.
  double bestMerit = bestLen + kErrorWeight * endError(best) / rho;
  for (int i = 0; i < repairCount; ++i) {
    const Candidate& c = repairs[i];
    const double len = c.seg[0] + c.seg[1] + c.seg[2];
    if (!(len < bestMerit)) continue;  // cannot win: merit >= length
    DubinsPath<double> p;
    p.word = c.word;
    p.rho = rho;
    p.valid = true;
    for (int j = 0; j < 3; ++j) p.seg[j] = c.seg[j];
    const double err = endError(p);
    const double merit = len + kErrorWeight * err / rho;
    if (err <= tolEnd && merit < bestMerit) {
      best = p;
      bestMerit = merit;
    }
  }
  return best;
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
