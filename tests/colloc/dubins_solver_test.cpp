// The collocation solver end to end: optimality against the analytic Dubins length (ours
// and OMPL's), dynamic feasibility by dense RK4 simulation of the returned controls,
// serial == parallel bit for bit, units, options, and bad input inside a batch.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <optional>
#include <random>
#include <stdexcept>
#include <vector>

#include "gto/colloc/backend.h"
#include "gto/models/dubins_path.h"
#include "colloc/optimality_check.h"
#include "colloc/test_pairs.h"
#include "models/ompl_reference.h"

namespace {

using gto::EdgeQuery;
using gto::EdgeResult;
using gto::EdgeStatus;

using gto::test::checkGaps;
using gto::test::dubinsLength;
using gto::test::simulate;
using gto::test::randomPairs;

#ifdef GTO_TEST_SANITIZE
constexpr int kOptimalityPairs = 200;
#else
constexpr int kOptimalityPairs = 1000;
#endif

// One test (one process under ctest) for the whole batch: solving it is the expensive part.
// The sanitizer build checks memory and UB on a fifth of the pairs; the targets are the
// main build's.
TEST(DubinsOptimality, ThousandPairsAgainstAnalyticDubinsAndRk4) {
  gto::CpuParallelBackend backend;
  gto::test::checkOptimality(backend, kOptimalityPairs);
}

TEST(DubinsSolver, ParallelIsBitIdenticalToSerial) {
  const auto qs = randomPairs(48, 77u, 2.0);
  const std::vector<gto::DubinsCar> cars{{3.0, 2.0}};
  gto::SolveOptions opt;
  opt.intervals = 24;
  gto::CpuSerialBackend serial;
  gto::CpuParallelBackend parallel(3);
  const auto a = serial.solve(qs, cars, opt);
  const auto b = parallel.solve(qs, cars, opt);
  const auto c = parallel.solve(qs, cars, opt);  // the pool is reused
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (const auto* r : {&b[i], &c[i]}) {
      EXPECT_EQ(a[i].status, r->status);
      EXPECT_EQ(std::memcmp(&a[i].cost, &r->cost, sizeof(double)), 0) << i;
      EXPECT_EQ(std::memcmp(&a[i].tf, &r->tf, sizeof(double)), 0) << i;
      EXPECT_EQ(a[i].iterations, r->iterations);
      EXPECT_EQ(a[i].totalIterations, r->totalIterations);
      ASSERT_EQ(a[i].trajectory.states.size(), r->trajectory.states.size());
      EXPECT_EQ(std::memcmp(a[i].trajectory.states.data(), r->trajectory.states.data(),
                            a[i].trajectory.states.size() * sizeof(a[i].trajectory.states[0])),
                0);
      EXPECT_EQ(a[i].trajectory.controls, r->trajectory.controls);
    }
  }
}

TEST(DubinsSolver, PhysicalUnits) {
  // rho = 5 m, v = 2 m/s: cost is the length at rho = 5, t_f = cost / v, |u| <= v / rho.
  const double rho = 5.0, v = 2.0;
  const auto qs = randomPairs(40, 3u, rho);
  const std::vector<gto::DubinsCar> cars{{v, rho}};
  gto::SolveOptions opt;
  opt.intervals = 48;
  gto::CpuParallelBackend backend;
  const auto res = backend.solve(qs, cars, opt);
  for (std::size_t i = 0; i < qs.size(); ++i) {
    ASSERT_EQ(res[i].status, EdgeStatus::kConverged) << i;
    const double ref = dubinsLength(qs[i], rho);
    EXPECT_GE(res[i].cost, ref * (1 - 1e-3));
    EXPECT_NEAR(res[i].tf, res[i].cost / v, 1e-9 * res[i].cost);
    for (double u : res[i].trajectory.controls) EXPECT_LE(std::abs(u), v / rho * (1 + 1e-9));
    EXPECT_NEAR(res[i].trajectory.times.back(), res[i].tf, 1e-9 * res[i].tf);
    const auto end = simulate(res[i].trajectory, 10);
    EXPECT_LE(std::hypot(end[0] - qs[i].goal[0], end[1] - qs[i].goal[1]), 1e-3 * res[i].cost);
  }
}

TEST(DubinsSolver, SplinesInterpolateKnotsAndMeetTheDynamicsAtMidpoints) {
  const auto qs = randomPairs(10, 11u, 1.0);
  const std::vector<gto::DubinsCar> cars{{1.5, 1.0}};
  gto::SolveOptions opt;
  opt.intervals = 20;
  const auto res = gto::CpuSerialBackend().solve(qs, cars, opt);
  for (const auto& r : res) {
    ASSERT_EQ(r.status, EdgeStatus::kConverged);
    const auto& tr = r.trajectory;
    for (int k = 0; k <= tr.intervals(); ++k) {
      const auto s = tr.stateAt(tr.times[k]);
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(s[j], tr.states[k][j], 1e-9);
    }
    for (int k = 0; k < tr.intervals(); ++k) {
      const double tm = 0.5 * (tr.times[k] + tr.times[k + 1]), e = 1e-6;
      const auto a = tr.stateAt(tm - e), b = tr.stateAt(tm + e), m = tr.stateAt(tm);
      EXPECT_NEAR((b[0] - a[0]) / (2 * e), tr.speed * std::cos(m[2]), 1e-6);
      EXPECT_NEAR((b[1] - a[1]) / (2 * e), tr.speed * std::sin(m[2]), 1e-6);
      EXPECT_NEAR((b[2] - a[2]) / (2 * e), tr.controlAt(tm), 1e-6);
    }
  }
}

TEST(DubinsSolver, BadInputGetsAStatusAndLeavesTheBatchAlone) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  auto good = randomPairs(4, 21u, 1.0);
  std::vector<EdgeQuery> batch;
  batch.push_back(good[0]);
  EdgeQuery q = good[1];
  q.start[0] = nan;
  batch.push_back(q);  // 1: NaN start
  batch.push_back(good[1]);
  q = good[2];
  q.goal[2] = inf;
  batch.push_back(q);  // 3: inf goal
  q = good[2];
  q.goal = q.start;
  batch.push_back(q);  // 4: start == goal
  q = good[3];
  q.car = 1;
  batch.push_back(q);  // 5: rho <= 0
  q.car = 2;
  batch.push_back(q);  // 6: v <= 0
  q.car = 7;
  batch.push_back(q);  // 7: no such car
  batch.push_back(good[2]);
  batch.push_back(good[3]);
  const std::vector<gto::DubinsCar> cars{{1.0, 1.0}, {1.0, 0.0}, {-1.0, 1.0}};
  gto::SolveOptions opt;
  opt.intervals = 16;
  const auto res = gto::CpuParallelBackend(2).solve(batch, cars, opt);
  const std::vector<int> bad{1, 3, 4, 5, 6, 7};
  for (int i : bad) {
    EXPECT_EQ(res[i].status, EdgeStatus::kBadInput) << i;
    EXPECT_FALSE(res[i].message.empty()) << i;
  }
  // The good edges are exactly what they are alone.
  const std::vector<EdgeQuery> alone{good[0], good[1], good[2], good[3]};
  const auto ref = gto::CpuSerialBackend().solve(alone, cars, opt);
  const std::vector<std::pair<int, int>> same{{0, 0}, {2, 1}, {8, 2}, {9, 3}};
  for (auto [i, j] : same) {
    EXPECT_EQ(res[i].status, EdgeStatus::kConverged);
    EXPECT_EQ(res[i].cost, ref[j].cost);
    EXPECT_EQ(res[i].trajectory.controls, ref[j].trajectory.controls);
  }
}

TEST(DubinsSolver, BatchLevelErrorsThrowAndEmptyBatchIsEmpty) {
  const auto qs = randomPairs(2, 1u, 1.0);
  const std::vector<gto::DubinsCar> cars{{1.0, 1.0}};
  gto::CpuSerialBackend be;
  gto::SolveOptions opt;
  for (int n : {-3, 0, 1, gto::kMaxIntervals + 1}) {
    opt.intervals = n;
    EXPECT_THROW(be.solve(qs, cars, opt), std::invalid_argument) << n;
  }
  opt = gto::SolveOptions();
  opt.starts = 0;
  EXPECT_THROW(be.solve(qs, cars, opt), std::invalid_argument);
  opt.starts = gto::kMaxStarts + 1;
  EXPECT_THROW(be.solve(qs, cars, opt), std::invalid_argument);
  opt = gto::SolveOptions();
  opt.tol = -1;
  EXPECT_THROW(be.solve(qs, cars, opt), std::invalid_argument);
  opt = gto::SolveOptions();
  EXPECT_THROW(be.solve(qs, std::vector<gto::DubinsCar>{}, opt), std::invalid_argument);
  EXPECT_TRUE(be.solve(std::vector<EdgeQuery>{}, cars, opt).empty());
  EXPECT_TRUE(gto::CpuParallelBackend(2).solve(std::vector<EdgeQuery>{}, cars, opt).empty());
}

TEST(DubinsSolver, IterationLimitAndHostileGuessesGetTheirStatus) {
  const auto qs = randomPairs(6, 17u, 1.0);
  const std::vector<gto::DubinsCar> cars{{1.0, 1.0}};
  gto::SolveOptions opt;
  opt.intervals = 32;
  opt.maxIterations = 2;
  for (const auto& r : gto::CpuSerialBackend().solve(qs, cars, opt)) {
    EXPECT_EQ(r.status, EdgeStatus::kMaxIterations);
    EXPECT_EQ(r.iterations, 2);
    EXPECT_EQ(r.trajectory.states.size(), 33u);  // the last iterate comes back
  }
  // A user guess far out of scale: a status, never a crash or a non-finite "converged".
  gto::Trajectory wild;
  for (int k = 0; k < 5; ++k) {
    wild.states.push_back({1e150 * (k % 2 ? 1 : -1), 3e149 * k, 1e140});
    wild.controls.push_back(1e100);
    wild.times.push_back(k * 1e-200);
  }
  opt.maxIterations = 200;
  std::vector<EdgeQuery> batch(qs.begin(), qs.end());
  batch[2].guess = &wild;
  const auto res = gto::CpuSerialBackend().solve(batch, cars, opt);
  if (res[2].status == EdgeStatus::kConverged) {
    EXPECT_TRUE(std::isfinite(res[2].cost));
    EXPECT_LE(res[2].maxDefect, 1e-8);
  } else {
    EXPECT_TRUE(res[2].status == EdgeStatus::kNumericalFailure || res[2].status == EdgeStatus::kMaxIterations ||
                res[2].status == EdgeStatus::kLocallyInfeasible)
        << gto::edgeStatusName(res[2].status);
  }
  for (int i : {0, 1, 3, 4, 5}) EXPECT_EQ(res[i].status, EdgeStatus::kConverged);
}

TEST(DubinsSolver, IntervalCountExtremes) {
  const auto qs = randomPairs(3, 8u, 1.0);
  const std::vector<gto::DubinsCar> cars{{1.0, 1.0}};
  gto::SolveOptions opt;
  for (int n : {2, 3, 1024}) {
    opt.intervals = n;
    const auto res = gto::CpuSerialBackend().solve(qs, cars, opt);
    for (std::size_t i = 0; i < qs.size(); ++i) {
      EXPECT_NE(res[i].status, EdgeStatus::kBadInput);
      if (n == 1024) {
        ASSERT_EQ(res[i].status, EdgeStatus::kConverged);
        EXPECT_NEAR(res[i].cost, dubinsLength(qs[i], 1.0), 1e-3 * res[i].cost);
      }
    }
  }
}

TEST(DubinsSolver, GradedMeshPerIntervalDurations) {
  const auto qs = randomPairs(30, 14u, 1.0);
  const std::vector<gto::DubinsCar> cars{{2.0, 1.0}};
  gto::SolveOptions opt;
  opt.intervals = 40;
  const auto uniform = gto::CpuParallelBackend(2).solve(qs, cars, opt);
  // Finer near both ends (fractions 1 .. 4 .. 1).
  for (int j = 0; j < opt.intervals; ++j) opt.intervalFractions.push_back(1.0 + 3.0 * std::sin(M_PI * (j + 0.5) / 40));
  const auto graded = gto::CpuParallelBackend(2).solve(qs, cars, opt);
  for (std::size_t i = 0; i < qs.size(); ++i) {
    ASSERT_EQ(graded[i].status, EdgeStatus::kConverged) << i;
    ASSERT_EQ(uniform[i].status, EdgeStatus::kConverged) << i;
    const auto& tr = graded[i].trajectory;
    const double ratio = (tr.times[1] - tr.times[0]) / (tr.times[20] - tr.times[19]);
    EXPECT_NEAR(ratio, opt.intervalFractions[0] / opt.intervalFractions[19], 1e-9);
    EXPECT_DOUBLE_EQ(tr.times.back(), graded[i].tf);
    EXPECT_LE(graded[i].maxDefect, 1e-8);
    const double ref = dubinsLength(qs[i], 1.0);
    EXPECT_GE(graded[i].cost, ref * (1 - 1e-3));
    // Same local optimum as the uniform mesh where both found the global one.
    if (std::abs(uniform[i].cost - ref) < 1e-3 * ref) {
      EXPECT_NEAR(graded[i].cost, ref, 2e-3 * ref) << i;
    }
    const auto end = simulate(tr, 10);
    EXPECT_LE(std::hypot(end[0] - qs[i].goal[0], end[1] - qs[i].goal[1]), 1e-3 * graded[i].cost) << i;
  }
  gto::CpuSerialBackend be;
  opt.intervalFractions.resize(39);
  EXPECT_THROW(be.solve(qs, cars, opt), std::invalid_argument);
  opt.intervalFractions.assign(40, 1.0);
  opt.intervalFractions[3] = -1.0;
  EXPECT_THROW(be.solve(qs, cars, opt), std::invalid_argument);
}

TEST(DubinsSolver, FloatPrecisionTracksDouble) {
  const auto qs = randomPairs(100, 12u, 1.0);
  const std::vector<gto::DubinsCar> cars{{1.0, 1.0}};
  gto::SolveOptions opt;
  opt.intervals = 64;
  opt.precision = gto::Precision::kFloat;
  const auto res = gto::CpuParallelBackend().solve(qs, cars, opt);
  int within = 0, converged = 0;
  double worstMiss = 0;
  std::vector<double> gaps;
  for (std::size_t i = 0; i < qs.size(); ++i) {
    if (res[i].status != EdgeStatus::kConverged) continue;
    ++converged;
    const double ref = dubinsLength(qs[i], 1.0);
    gaps.push_back((res[i].cost - ref) / ref);
    within += std::abs(res[i].cost - ref) <= 0.01 * ref;
    EXPECT_GE(res[i].cost, ref * (1 - 1e-3)) << i;
    const auto end = simulate(res[i].trajectory, 10);
    const double miss = std::hypot(end[0] - qs[i].goal[0], end[1] - qs[i].goal[1]) / res[i].cost;
    worstMiss = std::max(worstMiss, miss);
    EXPECT_LE(miss, 1e-3) << i;
  }
  std::sort(gaps.begin(), gaps.end());
  std::printf("float: %d/100 converged, %d within 1%% of the analytic length, median gap %.4f%%, "
              "worst RK4 end miss %.2e x length\n", converged, within, gaps.empty() ? 0.0 : 100 * gaps[gaps.size() / 2], worstMiss);
  EXPECT_GE(converged, 98);
  EXPECT_GE(within, 98);
}

// Float at N = 200 from the warm start: a line search that stalls at rounding (the dual
// residual's float sums) ends as converged when the point is as good as the float solves that
// converge outright: its cost within 1e-3 of double's optimum, its controls taking the car to
// the goal under dense RK4. Before kDubinsAcceptDualFactor, 27 of these 200 edges failed (173 converged).
TEST(DubinsSolver, FloatAtN200AcceptsStallsAtRounding) {
#ifdef GTO_TEST_SANITIZE
  const int count = 40;
#else
  const int count = 200;
#endif
  const auto qs = randomPairs(count, 2026u, 1.0);
  const std::vector<gto::DubinsCar> cars{{1.0, 1.0}};
  gto::SolveOptions opt;
  opt.intervals = 200;
  opt.starts = 0;
  opt.dubinsWarmStart = true;
  const auto dbl = gto::CpuParallelBackend().solve(qs, cars, opt);
  opt.precision = gto::Precision::kFloat;
  const auto flt = gto::CpuParallelBackend().solve(qs, cars, opt);
  int converged = 0;
  double worstGap = 0, worstMiss = 0;
  for (int i = 0; i < count; ++i) {
    ASSERT_EQ(dbl[i].status, EdgeStatus::kConverged) << i << ": " << dbl[i].message;
    if (flt[i].status != EdgeStatus::kConverged) continue;
    ++converged;
    const double gap = std::abs(flt[i].cost - dbl[i].cost) / dbl[i].cost;
    worstGap = std::max(worstGap, gap);
    EXPECT_LE(gap, 1e-3) << i;
    const auto end = simulate(flt[i].trajectory, 10);
    const double miss = std::hypot(end[0] - qs[i].goal[0], end[1] - qs[i].goal[1]) / flt[i].cost;
    worstMiss = std::max(worstMiss, miss);
    EXPECT_LE(miss, 1e-3) << i;
    EXPECT_LE(flt[i].maxDefect, 1e-3) << i;
  }
  std::printf("float N = 200: %d/%d converged, worst cost gap to double %.2e, worst RK4 end miss %.2e x length\n",
              converged, count, worstGap, worstMiss);
  EXPECT_GE(converged, count * 97 / 100);
}

TEST(DubinsSolver, ChordCostWarmStartAndUserGuess) {
  const auto qs = randomPairs(20, 13u, 1.0);
  const std::vector<gto::DubinsCar> cars{{1.0, 1.0}};
  gto::SolveOptions opt;
  opt.intervals = 32;
  gto::CpuSerialBackend be;
  const auto base = be.solve(qs, cars, opt);
  opt.cost = gto::CostKind::kChordLength;
  const auto chord = be.solve(qs, cars, opt);
  opt.cost = gto::CostKind::kPathLength;
  opt.dubinsWarmStart = true;
  const auto warm = be.solve(qs, cars, opt);
  opt.dubinsWarmStart = false;
  for (std::size_t i = 0; i < qs.size(); ++i) {
    ASSERT_EQ(base[i].status, EdgeStatus::kConverged);
    ASSERT_EQ(chord[i].status, EdgeStatus::kConverged) << i;
    // Chords are shorter than the arcs they span, but only just at N = 32.
    EXPECT_LE(chord[i].cost, chord[i].tf + 1e-9);
    EXPECT_GE(chord[i].cost, 0.97 * dubinsLength(qs[i], 1.0));
    ASSERT_EQ(warm[i].status, EdgeStatus::kConverged);
    EXPECT_LE(warm[i].cost, base[i].cost + 1e-9);
    // A converged trajectory as the user's guess: the same optimum, quickly.
    EdgeQuery q = qs[i];
    q.guess = &base[i].trajectory;
    const auto again = be.solve(std::vector<EdgeQuery>{q}, cars, opt);
    // (An interior point restarts from the central path, so it saves starts, not iterations.)
    ASSERT_EQ(again[0].status, EdgeStatus::kConverged);
    EXPECT_NEAR(again[0].cost, base[i].cost, 1e-7 * base[i].cost);
    EXPECT_EQ(again[0].totalIterations, again[0].iterations);  // one start only
  }
}

// The analytic warm start alone (starts = 0): one start per edge, and on these pairs the
// optimum the seven generic starts find (the Dubins path lies in the global optimum's basin).
TEST(DubinsSolver, DubinsWarmStartAloneFindsTheMultiStartOptimum) {
  const auto qs = randomPairs(60, 29u, 5.0);
  const std::vector<gto::DubinsCar> cars{{2.0, 5.0}};
  gto::SolveOptions opt;
  opt.intervals = 32;
  gto::CpuSerialBackend be;
  const auto multi = be.solve(qs, cars, opt);
  opt.starts = 0;
  EXPECT_THROW(be.solve(qs, cars, opt), std::invalid_argument);  // no start at all
  opt.dubinsWarmStart = true;
  const auto warm = be.solve(qs, cars, opt);
  long warmIters = 0, multiIters = 0;
  for (std::size_t i = 0; i < qs.size(); ++i) {
    ASSERT_EQ(multi[i].status, EdgeStatus::kConverged) << i;
    ASSERT_EQ(warm[i].status, EdgeStatus::kConverged) << i;
    EXPECT_EQ(warm[i].start, 0);
    EXPECT_EQ(warm[i].totalIterations, warm[i].iterations);
    EXPECT_NEAR(warm[i].cost, multi[i].cost, 1e-7 * multi[i].cost) << i;
    warmIters += warm[i].totalIterations;
    multiIters += multi[i].totalIterations;
  }
  EXPECT_LT(5 * warmIters, multiIters);  // measured: about 8x fewer
}

// A stalled line search at the optimum is Ipopt's "acceptable level", not a failure. This pair
// (from solve_edges' seeded set) at N = 200 in double, with tol = dualTol = 1e-14: the line
// search stalls at a primal residual of 1.5e-15 and a dual one of 3.2e-14 (overall 3.2e-14,
// within 1000 tol; measured on the CPU, ca073d2's solves stalled at the default tolerances
// already, with a dual residual of 1e-7), at the cost of the default tolerances' solve to 2e-9.
// Without the acceptable rule it was kNumericalFailure ("line search failed").
TEST(DubinsSolver, StalledLineSearchAtTheOptimumIsAcceptable) {
  gto::EdgeQuery q;
  q.start = {3.035188, -6.322399, -0.780773};
  q.goal = {11.721312, 19.167231, -0.544111};
  const std::vector<gto::DubinsCar> cars{{1.0, 5.0}};
  gto::SolveOptions opt;
  opt.intervals = 200;
  opt.dubinsWarmStart = true;
  gto::CpuSerialBackend be;
  const auto multi = be.solve(std::vector<gto::EdgeQuery>{q}, cars, opt);
  opt.starts = 0;
  opt.tol = 1e-14;
  opt.dualTol = 1e-14;
  const auto warm = be.solve(std::vector<gto::EdgeQuery>{q}, cars, opt);
  ASSERT_EQ(multi[0].status, EdgeStatus::kConverged);
  ASSERT_EQ(warm[0].status, EdgeStatus::kConverged) << warm[0].message;
  EXPECT_NEAR(warm[0].cost, multi[0].cost, 1e-8 * multi[0].cost);
  EXPECT_LE(warm[0].maxDefect, 1e-12);
  // The rule never turns a poor point into a success: with a tolerance the iterate cannot
  // meet even at 1000 tol (1e-14 overall, against the 3.2e-14 it stalls at), the same stall
  // stays a failure.
  opt.tol = 1e-17;
  opt.dualTol = 1e-17;
  const auto strict = be.solve(std::vector<gto::EdgeQuery>{q}, cars, opt);
  EXPECT_NE(strict[0].status, EdgeStatus::kConverged);
}

// A float solve whose dual residual sits on its rounding floor ends there. This pair (row 576
// of the 1,000 pairs the device runs profile) at N = 32 in float: after iteration 1 (overall error
// 1.29e-4 against tol 1e-4) the last barrier parameter lifts the dual residual to 4.2e-4, where
// it stays; each line search after that cut its step to 2^-6 .. 2^-17, and the solve ran 10
// iterations (the last one's line search fifty trial points) to the same cost, while its GPU
// block held up the batch. Since a step cut to under 1/16 at the last barrier parameter ends a
// solve at the acceptable level, it stops after 2 (with the substitutions' rounding of
// 98d2d5e; other roundings take 2 anyway).
TEST(DubinsSolver, CutStepsOnTheFloatRoundingFloorEndTheSolve) {
  gto::EdgeQuery q;
  q.start = {45.475292446452009, 10.305710080864165, 2.7241866495482876};
  q.goal = {28.111957266399841, 18.909612695707317, 2.718750639657288};
  const std::vector<gto::DubinsCar> cars{{1.0, 1.0}};
  gto::SolveOptions opt;
  opt.intervals = 32;
  opt.starts = 0;
  opt.dubinsWarmStart = true;
  gto::CpuSerialBackend be;
  const auto dbl = be.solve(std::vector<gto::EdgeQuery>{q}, cars, opt);
  opt.precision = gto::Precision::kFloat;
  const auto flt = be.solve(std::vector<gto::EdgeQuery>{q}, cars, opt);
  ASSERT_EQ(dbl[0].status, EdgeStatus::kConverged);
  ASSERT_EQ(flt[0].status, EdgeStatus::kConverged) << flt[0].message;
  EXPECT_LE(flt[0].iterations, 3);
  EXPECT_NEAR(flt[0].cost, dbl[0].cost, 1e-5 * dbl[0].cost);
  EXPECT_LE(flt[0].maxDefect, 1e-4);
}

// Edges whose line search fails above the last barrier parameter, in float: the barrier
// problem is solved as far as float allows (its error stays above kappaEps mu, so mu would not
// move), and the solve goes on with the next barrier parameter instead of failing. Rows 2830
// and 8 of the twentieth session's 3,000 pairs (seeds 11, 12, 13): at N = 200 the first failed
// at iteration 10, at N = 1024 the second at iteration 5, cost 2.7e-3 above double's.
TEST(DubinsSolver, AStalledBarrierProblemMovesToTheNextBarrierParameter) {
  struct Case {
    int n;
    gto::EdgeQuery q;
  };
  std::vector<Case> cases(2);
  cases[0].n = 200;
  cases[0].q.start = {67.099233845720633, 24.68375482824759, -1.1316777041608166};
  cases[0].q.goal = {63.998467718043003, 21.38886973823104, -2.5076336261297865};
  cases[1].n = 1024;
  cases[1].q.start = {62.402984481084211, 33.231425178771488, -2.6702898618670403};
  cases[1].q.goal = {56.88460991628461, 39.739705150938811, -0.88348785463921553};
  const std::vector<gto::DubinsCar> cars{{1.0, 1.0}};
  gto::CpuSerialBackend be;
  for (const Case& c : cases) {
    gto::SolveOptions opt;
    opt.intervals = c.n;
    opt.starts = 0;
    opt.dubinsWarmStart = true;
    const auto dbl = be.solve(std::vector<gto::EdgeQuery>{c.q}, cars, opt);
    opt.precision = gto::Precision::kFloat;
    const auto flt = be.solve(std::vector<gto::EdgeQuery>{c.q}, cars, opt);
    ASSERT_EQ(dbl[0].status, EdgeStatus::kConverged) << "N = " << c.n;
    ASSERT_EQ(flt[0].status, EdgeStatus::kConverged) << "N = " << c.n << ": " << flt[0].message;
    EXPECT_LE(flt[0].iterations, 30) << "N = " << c.n;
    EXPECT_NEAR(flt[0].cost, dbl[0].cost, 5e-4 * dbl[0].cost) << "N = " << c.n;
    EXPECT_LE(flt[0].maxDefect, 1e-4) << "N = " << c.n;
  }
}

}  // namespace
