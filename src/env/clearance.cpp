// The host's dense trajectory check: the GTO_HD interval template with the forest's grid as
// the clearance query.
#include "gto/env/clearance.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace gto::env {

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

}  // namespace

void checkClearanceInput(const Trajectory& tr, double margin, double maxStep) {
  const std::string where = "trajectoryClearance: ";
  if (tr.states.empty()) throw std::invalid_argument(where + "the trajectory is empty");
  if (tr.times.size() != tr.states.size())
    throw std::invalid_argument(where + std::to_string(tr.times.size()) + " times for " +
                                std::to_string(tr.states.size()) + " knots");
  if (!(tr.speed > 0) || !std::isfinite(tr.speed))
    throw std::invalid_argument(where + "speed " + num(tr.speed) + " must be positive and finite");
  for (std::size_t k = 0; k < tr.states.size(); ++k) {
    const auto& s = tr.states[k];
    if (!std::isfinite(s[0]) || !std::isfinite(s[1]) || !std::isfinite(s[2]) || !std::isfinite(tr.times[k]))
      throw std::invalid_argument(where + "knot " + std::to_string(k) + " is not finite");
    if (k > 0 && (!(tr.times[k] > tr.times[k - 1]) || !std::isfinite(tr.times[k] - tr.times[k - 1])))
      throw std::invalid_argument(where + "times must increase: times[" + std::to_string(k) +
                                  "] = " + num(tr.times[k]) + " after " + num(tr.times[k - 1]));
  }
  if (!(margin >= 0) || !std::isfinite(margin))
    throw std::invalid_argument(where + "margin " + num(margin) + " must be >= 0 and finite");
  if (!(maxStep >= 0) || !std::isfinite(maxStep))
    throw std::invalid_argument(where + "maxStep " + num(maxStep) + " must be >= 0 and finite (0: default)");
}

ClearanceReport trajectoryClearance(const Forest2D& forest, const Trajectory& trajectory, double margin,
                                    double maxStep) {
  checkClearanceInput(trajectory, margin, maxStep);
  const double step = maxStep > 0 ? maxStep : kDefaultClearanceStep;
  const auto clear = [&forest](double x, double y) { return forest.clearance(x, y); };
  const auto& st = trajectory.states;
  ClearanceReport rep;
  if (st.size() == 1) {  // a single pose: its clearance is exact
    rep.minClearance = clear(st[0][0], st[0][1]);
    rep.timeOfMin = trajectory.times[0];
    rep.samples = 1;
  } else {
    double minSample = 0;
    for (std::size_t i = 0; i + 1 < st.size(); ++i) {
      const double h = trajectory.times[i + 1] - trajectory.times[i];
      double bx[4], by[4];
      // std::cos/std::sin reduce any angle exactly, as Trajectory::stateAt does; gto::sincos
      // (the device's) is accurate only for moderate ones.
      const auto &a = st[i], &c = st[i + 1];
      hermiteBezierCS(a[0], a[1], std::cos(a[2]), std::sin(a[2]), c[0], c[1], std::cos(c[2]), std::sin(c[2]),
                      h * trajectory.speed, bx, by);
      const int m = intervalSubdivisions(bezierSpeedBound(bx, by, h), h, step);
      const IntervalClearance<double> ic = intervalClearance(bx, by, h, m, clear);
      rep.samples += m + 1;
      rep.slack = std::max(rep.slack, ic.slack);
      if (i == 0 || ic.bound < rep.minClearance) rep.minClearance = ic.bound;
      if (i == 0 || ic.minSample < minSample) {
        minSample = ic.minSample;
        rep.timeOfMin = trajectory.times[i] + ic.sMin * h;
      }
    }
  }
  rep.collisionFree = rep.minClearance >= margin;
  return rep;
}

}  // namespace gto::env
