// Shared by the steering tests: solver options that keep CI fast, a small seeded forest, OMPL
// log control and seeding, and the independent re-check of an edge (re-solved on a fresh
// serial backend, certified directly by env::trajectoryClearance, not by BatchSteer).
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "gto/colloc/backend.h"
#include "gto/env/clearance.h"
#include "gto/env/forest.h"
#include "gto/steer/batch_steer.h"

namespace gto::test {

/// Fixed seed of the steering tests.
constexpr unsigned kSteerSeed = 20260501u;

/// N = 16 with the analytic Dubins warm start and one generic start: about 1 ms an edge.
inline SolveOptions fastSolveOptions() {
  SolveOptions o;
  o.intervals = 16;
  o.starts = 1;
  o.dubinsWarmStart = true;
  return o;
}

/// A BatchSteer configuration for tests: serial backend, the options above, car (v = 1, rho).
inline steer::BatchSteerConfig testConfig(double rho = 2.0, const env::Forest2D* forest = nullptr) {
  steer::BatchSteerConfig c;
  c.backend = "serial";
  c.solve = fastSolveOptions();
  c.car.speed = 1.0;
  c.car.rho = rho;
  c.forest = forest;
  return c;
}

/// The planners' forest: 30 m x 30 m, 10 trees of radius 0.8..1.6 m, clearings of 4 m around
/// the start (4, 4) and the goal (26, 26).
inline env::Forest2D smallForest(std::uint64_t seed = kSteerSeed) {
  env::ForestParams p;
  p.bounds = {0, 0, 30, 30};
  p.trees = 10;
  p.minRadius = 0.8;
  p.maxRadius = 1.6;
  p.clearStart = {4, 4};
  p.clearGoal = {26, 26};
  p.clearRadius = 4.0;
  p.seed = seed;
  return env::generateForest(p);
}

/// Sets OMPL's log level for a scope (planners print progress at LOG_INFO).
class ScopedOmplLogLevel {
 public:
  explicit ScopedOmplLogLevel(ompl::msg::LogLevel level) : previous_(ompl::msg::getLogLevel()) {
    ompl::msg::setLogLevel(level);
  }
  ~ScopedOmplLogLevel() { ompl::msg::setLogLevel(previous_); }
  ScopedOmplLogLevel(const ScopedOmplLogLevel&) = delete;
  ScopedOmplLogLevel& operator=(const ScopedOmplLogLevel&) = delete;

 private:
  ompl::msg::LogLevel previous_;
};

/// Reseeds OMPL's seed generator, so that the RNGs a test creates afterwards do not depend on
/// which tests ran before. OMPL logs an error when RNGs already exist (the reseeding still
/// takes effect for new ones, which is all a test needs), so the log is silenced around it.
inline void reseedOmpl(unsigned seed) {
  ScopedOmplLogLevel quiet(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(seed);
}

/// Records OMPL log messages (to count what BatchSteer logs).
class CapturingOutputHandler : public ompl::msg::OutputHandler {
 public:
  /// Keeps the text.
  void log(const std::string& text, ompl::msg::LogLevel, const char*, int) override { lines.push_back(text); }
  std::vector<std::string> lines;  ///< messages in order
};

/// What the independent re-check of one edge found.
struct EdgeRecheck {
  bool converged = false;      ///< the fresh solve converged
  double maxDefect = 0;        ///< its defect
  double minClearance = 0;     ///< env::trajectoryClearance's certified bound
  bool collisionFree = false;  ///< and its verdict
  double cost = 0;             ///< its cost [m]
  double rk4EndError = 0;      ///< |end of the car driven by the trajectory's controls - goal| [m]
};

/// Re-solves start -> goal on a fresh serial backend (no cache, no BatchSteer), checks it
/// densely with env::trajectoryClearance, and drives the car with the trajectory's controls
/// (RK4, 200 steps an interval) to see where it really ends.
inline EdgeRecheck recheckEdge(const steer::Pose& start, const steer::Pose& goal, const DubinsCar& car,
                               const SolveOptions& opt, const env::Forest2D& forest, double margin) {
  EdgeRecheck out;
  CpuSerialBackend backend;
  EdgeQuery q;
  q.start = start;
  q.goal = goal;
  const std::vector<DubinsCar> cars{car};
  const std::vector<EdgeResult> r = backend.solve(std::vector<EdgeQuery>{q}, cars, opt);
  out.converged = r[0].status == EdgeStatus::kConverged;
  out.maxDefect = r[0].maxDefect;
  out.cost = r[0].cost;
  if (!out.converged) return out;
  const Trajectory& tr = r[0].trajectory;
  const env::ClearanceReport rep = env::trajectoryClearance(forest, tr, margin);
  out.minClearance = rep.minClearance;
  out.collisionFree = rep.collisionFree;
  double s[3] = {start[0], start[1], start[2]};
  auto f = [&](const double* x, double t, double* dx) {
    dx[0] = car.speed * std::cos(x[2]);
    dx[1] = car.speed * std::sin(x[2]);
    dx[2] = tr.controlAt(t);
  };
  for (int i = 0; i < tr.intervals(); ++i) {
    const int steps = 200;
    const double h = (tr.times[i + 1] - tr.times[i]) / steps;
    for (int k = 0; k < steps; ++k) {
      const double t = tr.times[i] + k * h;
      double k1[3], k2[3], k3[3], k4[3], y[3];
      f(s, t, k1);
      for (int j = 0; j < 3; ++j) y[j] = s[j] + 0.5 * h * k1[j];
      f(y, t + 0.5 * h, k2);
      for (int j = 0; j < 3; ++j) y[j] = s[j] + 0.5 * h * k2[j];
      f(y, t + 0.5 * h, k3);
      for (int j = 0; j < 3; ++j) y[j] = s[j] + h * k3[j];
      f(y, t + h, k4);
      for (int j = 0; j < 3; ++j) s[j] += h / 6.0 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
    }
  }
  out.rk4EndError = std::hypot(s[0] - goal[0], s[1] - goal[1]);
  return out;
}

}  // namespace gto::test
