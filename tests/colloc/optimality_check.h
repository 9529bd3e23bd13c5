// The optimality and feasibility check of the Dubins solver, shared by the CPU and CUDA
// backend tests: seeded pairs against the analytic Dubins length (ours and OMPL's) and a
// dense RK4 simulation of the returned controls (independent of the collocation splines).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <vector>

#include "colloc/test_pairs.h"
#include "gto/colloc/backend.h"
#include "models/ompl_reference.h"

namespace gto::test {

/// Classic RK4 of (v cos th, v sin th, u(t)) with u linear between knots, `sub` steps
/// per interval; returns the end state. Independent of the collocation splines.
inline std::array<double, 3> simulate(const gto::Trajectory& tr, int sub) {
  std::array<double, 3> s = tr.states[0];
  const double v = tr.speed;
  auto f = [&](const std::array<double, 3>& q, double u) {
    return std::array<double, 3>{v * std::cos(q[2]), v * std::sin(q[2]), u};
  };
  for (int i = 0; i + 1 < static_cast<int>(tr.times.size()); ++i) {
    const double h = (tr.times[i + 1] - tr.times[i]) / sub;
    for (int k = 0; k < sub; ++k) {
      const double t = tr.times[i] + k * h;
      auto u = [&](double tt) {
        const double a = (tt - tr.times[i]) / (tr.times[i + 1] - tr.times[i]);
        return (1 - a) * tr.controls[i] + a * tr.controls[i + 1];
      };
      const auto k1 = f(s, u(t));
      std::array<double, 3> q;
      for (int j = 0; j < 3; ++j) q[j] = s[j] + 0.5 * h * k1[j];
      const auto k2 = f(q, u(t + 0.5 * h));
      for (int j = 0; j < 3; ++j) q[j] = s[j] + 0.5 * h * k2[j];
      const auto k3 = f(q, u(t + 0.5 * h));
      for (int j = 0; j < 3; ++j) q[j] = s[j] + h * k3[j];
      const auto k4 = f(q, u(t + h));
      for (int j = 0; j < 3; ++j) s[j] += h / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
    }
  }
  return s;
}

/// Checks the gap distribution against a reference length per pair (nullopt: skipped).
inline void checkGaps(const std::vector<EdgeResult>& res, const std::vector<std::optional<double>>& ref,
               const char* what) {
  std::vector<double> gaps;
  int within1 = 0, total = 0;
  int hist[5] = {0, 0, 0, 0, 0};  // < 0.01 %, < 0.1 %, < 1 %, < 10 %, >= 10 %
  for (std::size_t i = 0; i < res.size(); ++i) {
    if (!ref[i]) continue;
    ++total;
    if (res[i].status != EdgeStatus::kConverged) {
      ++hist[4];
      continue;
    }
    const double g = (res[i].cost - *ref[i]) / *ref[i];
    gaps.push_back(g);
    within1 += g <= 0.01;
    const double ag = std::abs(g);
    hist[ag < 1e-4 ? 0 : ag < 1e-3 ? 1 : ag < 1e-2 ? 2 : ag < 1e-1 ? 3 : 4]++;
  }
  ASSERT_FALSE(gaps.empty());
  std::sort(gaps.begin(), gaps.end());
  const double median = gaps[gaps.size() / 2];
  std::printf("[%s] %d pairs: within 1%%: %d (%.2f%%), median gap %.5f%%, min %.5f%%, max %.3f%%\n"
              "  |gap| < 0.01%%: %d, < 0.1%%: %d, < 1%%: %d, < 10%%: %d, >= 10%% or not converged: %d\n",
              what, total, within1, 100.0 * within1 / total, 100 * median, 100 * gaps.front(), 100 * gaps.back(),
              hist[0], hist[1], hist[2], hist[3], hist[4]);
  EXPECT_GE(within1, 0.995 * total) << what;
  EXPECT_LE(median, 0.0005) << what;
  EXPECT_GE(gaps.front(), -0.001) << what << ": below the analytic optimum, so the dynamics are not met";
}

/// pairCount seeded pairs at N = 64 through backend: within 1% of the analytic length for
/// 99.5%, median gap <= 0.05%, never below it; RK4 end misses <= 1e-3 x length.
inline void checkOptimality(SteerBackend& backend, int pairCount) {
  const auto queries = randomPairs(pairCount, 20261213u, 1.0);
  gto::SolveOptions opt;
  opt.intervals = 64;
  const std::vector<gto::DubinsCar> cars{{1.0, 1.0}};
  const auto results = backend.solve(queries, cars, opt);

  // Optimality against our analytic Dubins length and against OMPL's where it answers.
  std::vector<std::optional<double>> ours;
  for (const auto& q : queries) ours.push_back(dubinsLength(q, 1.0));
  checkGaps(results, ours, "ours");
  std::vector<gto::test::PosePair> pairs;
  for (const auto& q : queries) pairs.push_back({q.start, q.goal});
  const auto ompl = gto::test::omplDubinsDistances(pairs, 1.0);
  const auto answered = std::count_if(ompl.begin(), ompl.end(), [](const auto& r) { return r.has_value(); });
  std::printf("OMPL answered %ld of %zu pairs\n", static_cast<long>(answered), ompl.size());
  ASSERT_GT(answered, pairCount / 2);
  checkGaps(results, ompl, "OMPL");

  // Feasibility: RK4 of the returned controls at 10x the knot resolution.
  int checked = 0, converged = 0;
  double worst = 0, worstHeading = 0, worstViolation = 0;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const EdgeResult& r = results[i];
    if (r.status != EdgeStatus::kConverged) continue;
    ++converged;
    EXPECT_LE(r.maxDefect, 1e-8) << "pair " << i;
    ++checked;
    const auto end = simulate(r.trajectory, 10);
    const auto& g = queries[i].goal;
    const double miss = std::hypot(end[0] - g[0], end[1] - g[1]) / r.cost;
    const double headingMiss = std::abs(std::remainder(end[2] - g[2], 2 * M_PI));
    worst = std::max(worst, miss);
    worstHeading = std::max(worstHeading, headingMiss);
    worstViolation = std::max(worstViolation, r.maxBoundViolation);
    EXPECT_LE(miss, 1e-3) << "pair " << i;
    EXPECT_LE(headingMiss, 1e-3) << "pair " << i;
    EXPECT_LE(r.maxBoundViolation, 1e-6) << "pair " << i;
    for (double u : r.trajectory.controls) EXPECT_LE(std::abs(u), 1.0 + 1e-6);
  }
  std::printf("RK4 (10 steps per interval): %d edges, worst end miss %.2e x length, heading %.2e rad, "
              "bound violation %.1e\n", checked, worst, worstHeading, worstViolation);
  EXPECT_EQ(converged, pairCount);
}


}  // namespace gto::test
