// Dense trajectory clearance: the Bezier form against Trajectory::stateAt, the speed bound
// against finite differences, and the certified bound against brute-force sampling of
// stateAt (1e5 samples per interval) on solver trajectories and hand-made ones, including
// paths that cross a tree between knots that are both clear of it.
#include "gto/env/clearance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "gto/colloc/backend.h"

namespace {

using gto::Trajectory;
using gto::env::ClearanceReport;
using gto::env::Forest2D;
using gto::env::Rect;
using gto::env::Tree;

/// Two-knot (or more) trajectory with the given knots and times.
Trajectory makeTrajectory(std::vector<std::array<double, 3>> states, std::vector<double> times, double speed = 1.0) {
  Trajectory t;
  t.states = std::move(states);
  t.times = std::move(times);
  t.controls.assign(t.states.size(), 0.0);
  t.speed = speed;
  return t;
}

/// The reference: clearance at `perInterval` equally spaced times of every interval,
/// evaluated through Trajectory::stateAt (the library's other spline code).
struct Dense {
  double min;
  double time;
};
Dense denseMinimum(const Forest2D& f, const Trajectory& tr, int perInterval) {
  Dense d{std::numeric_limits<double>::infinity(), 0};
  for (std::size_t i = 0; i + 1 < tr.times.size(); ++i)
    for (int k = 0; k <= perInterval; ++k) {
      const double t = tr.times[i] + (tr.times[i + 1] - tr.times[i]) * k / perInterval;
      const auto s = tr.stateAt(t);
      const double c = f.clearance(s[0], s[1]);
      if (c < d.min) d = {c, t};
    }
  return d;
}

TEST(ClearanceMath, BezierIsTheHermiteSpline) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const double h = 0.1 + 5 * (U(rng) + 1), v = 0.5 + (U(rng) + 1);
    const Trajectory tr =
        makeTrajectory({{10 * U(rng), 10 * U(rng), 4 * U(rng)}, {10 * U(rng), 10 * U(rng), 4 * U(rng)}}, {0.0, h}, v);
    double bx[4], by[4];
    gto::env::hermiteBezier(tr.states[0][0], tr.states[0][1], tr.states[0][2], tr.states[1][0], tr.states[1][1],
                            tr.states[1][2], h * v, bx, by);
    const double bound = gto::env::bezierSpeedBound(bx, by, h);
    for (int k = 0; k <= 50; ++k) {
      const double s = k / 50.0;
      double x, y;
      gto::env::bezierPoint(bx, by, s, &x, &y);
      const auto p = tr.stateAt(s * h);
      ASSERT_NEAR(x, p[0], 1e-12);
      ASSERT_NEAR(y, p[1], 1e-12);
      // The speed bound holds: central differences of stateAt never exceed it.
      const double dt = 1e-6 * h, t = std::min(std::max(s * h, dt), h - dt);
      const auto a = tr.stateAt(t - dt), b = tr.stateAt(t + dt);
      EXPECT_LE(std::hypot(b[0] - a[0], b[1] - a[1]) / (2 * dt), bound * (1 + 1e-6)) << "trial " << trial;
    }
    // End speeds are exactly v: the bound is at least v.
    EXPECT_GE(bound, v * (1 - 1e-12));
  }
}

TEST(ClearanceMath, PointAndRectangleTemplatesInDoubleAndFloat) {
  const double bounds[4] = {0, 0, 100, 50};
  const double tx[3] = {20, 60, 60}, ty[3] = {20, 25, 30}, tr[3] = {2, 1, 4};
  EXPECT_DOUBLE_EQ(gto::env::forestClearance(bounds, tx, ty, tr, 3, 20.0, 25.0), 3.0);
  EXPECT_DOUBLE_EQ(gto::env::forestClearance(bounds, tx, ty, tr, 3, 60.0, 30.0), -4.0);
  EXPECT_DOUBLE_EQ(gto::env::forestClearance(bounds, tx, ty, tr, 3, 1.0, 45.0), 1.0);
  EXPECT_DOUBLE_EQ(gto::env::forestClearance(bounds, tx, ty, tr, 0, 103.0, 54.0), -5.0);
  EXPECT_DOUBLE_EQ(gto::env::rectClearance(0.0, 0.0, 100.0, 50.0, 50.0, 25.0), 25.0);
  // The float instantiation (what a float kernel would run) agrees with double.
  const float bf[4] = {0, 0, 100, 50};
  const float txf[3] = {20, 60, 60}, tyf[3] = {20, 25, 30}, trf[3] = {2, 1, 4};
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> U(-10.0, 110.0);
  for (int k = 0; k < 1000; ++k) {
    const float x = static_cast<float>(U(rng)), y = static_cast<float>(U(rng) / 2);
    const double want = gto::env::forestClearance(bounds, tx, ty, tr, 3, double(x), double(y));
    EXPECT_NEAR(gto::env::forestClearance(bf, txf, tyf, trf, 3, x, y), want, 1e-4);
  }
}

TEST(ClearanceMath, SubdivisionsMeetTheStep) {
  EXPECT_EQ(gto::env::intervalSubdivisions(2.0, 1.0, 0.5), 4);  // L h = 2 m at 0.5 m
  EXPECT_EQ(gto::env::intervalSubdivisions(2.0, 1.0, 0.3), 7);  // ceil(6.67)
  EXPECT_EQ(gto::env::intervalSubdivisions(1.0, 0.1, 1.0), 1);  // shorter than one step
  EXPECT_EQ(gto::env::intervalSubdivisions(1.0, 1.0, 1e-30), gto::env::kMaxIntervalSubdivisions);
  EXPECT_EQ(gto::env::intervalSubdivisions(std::nan(""), 1.0, 1.0), 1);
}

/// Checks a report against the dense reference: a lower bound, within the slack of it.
void expectCertified(const Forest2D& f, const Trajectory& tr, double maxStep, const char* what) {
  const ClearanceReport rep = gto::env::trajectoryClearance(f, tr, 0.0, maxStep);
  const Dense dense = denseMinimum(f, tr, 100000);
  const double step = maxStep > 0 ? maxStep : gto::env::kDefaultClearanceStep;
  EXPECT_LE(rep.minClearance, dense.min + 1e-12) << what << ": the bound must not exceed any sample";
  EXPECT_LE(rep.slack, step / 2 * (1 + 1e-12)) << what;
  // bound >= (smallest sample) - slack >= (true minimum) - slack, and dense.min is at most
  // L h / 2e5 (below 1e-4 m for these intervals) above the true minimum.
  EXPECT_GE(rep.minClearance, dense.min - rep.slack - 1e-4) << what << ": the bound is too loose";
  EXPECT_GT(rep.samples, tr.intervals());
  // The reported time is where the trajectory comes (nearly) closest.
  const auto at = tr.stateAt(rep.timeOfMin);
  EXPECT_LE(f.clearance(at[0], at[1]), dense.min + 2 * rep.slack + 1e-9) << what;
}

TEST(ClearanceTrajectory, SolverTrajectoriesAgainstDenseSampling) {
  gto::env::ForestParams fp;
  fp.seed = 9;
  fp.trees = 100;
  const Forest2D f = gto::env::generateForest(fp);
  // The solver knows no trees, so its paths cross some of them: both signs get tested.
  std::vector<gto::EdgeQuery> qs(4);
  qs[0].start = {5, 5, 0.3};
  qs[0].goal = {40, 30, 2.0};
  qs[1].start = {60, 20, -1.0};
  qs[1].goal = {70, 60, 3.0};
  qs[2].start = {20, 80, 1.5};
  qs[2].goal = {30, 70, -1.5};  // needs a loop-like turn
  qs[3].start = {80, 80, 0.0};
  qs[3].goal = {50, 50, 0.0};
  const std::vector<gto::DubinsCar> cars = {{1.0, 5.0}};
  gto::SolveOptions opt;
  opt.intervals = 12;
  opt.starts = 3;
  const auto res = gto::CpuSerialBackend().solve(qs, cars, opt);
  int negative = 0, positive = 0;
  for (std::size_t e = 0; e < res.size(); ++e) {
    ASSERT_EQ(res[e].status, gto::EdgeStatus::kConverged) << "edge " << e;
    const Trajectory& tr = res[e].trajectory;
    const std::string what = "edge " + std::to_string(e);
    expectCertified(f, tr, 0.0, what.c_str());
    expectCertified(f, tr, 0.5, (what + " coarse").c_str());
    const double m = gto::env::trajectoryClearance(f, tr).minClearance;
    (m < 0 ? negative : positive) += 1;
  }
  EXPECT_GT(negative, 0);
  EXPECT_GT(positive, 0);
}

TEST(ClearanceTrajectory, CrossingATreeBetweenClearKnotsIsACollision) {
  // A straight pass through a tree's centre: both knots are far from it.
  const Forest2D f(Rect{0, 0, 100, 100}, {{50, 50, 2}, {20, 80, 1}});
  const Trajectory line = makeTrajectory({{10, 50, 0}, {90, 50, 0}}, {0, 80});
  EXPECT_GT(f.clearance(10, 50), 5.0);
  EXPECT_GT(f.clearance(90, 50), 5.0);
  for (double step : {0.0, 0.1, 5.0, 1000.0}) {  // 1000 m: the knots are the only samples
    const ClearanceReport rep = gto::env::trajectoryClearance(f, line, 0.0, step);
    EXPECT_FALSE(rep.collisionFree) << "step " << step;
    EXPECT_LE(rep.minClearance, -2.0 + 1e-12) << "step " << step;
    EXPECT_GE(rep.minClearance, -2.0 - rep.slack - 1e-9) << "step " << step;
  }
  EXPECT_NEAR(gto::env::trajectoryClearance(f, line).timeOfMin, 40.0, 0.05);
  // A curved interval: up from (45, 50), down into (55, 50); its top (50, 55) is the centre of
  // a small tree that both knots are more than 6 m away from.
  const Forest2D g(Rect{0, 0, 100, 100}, {{50, 55, 0.5}});
  const Trajectory arc = makeTrajectory({{45, 50, M_PI / 2}, {55, 50, -M_PI / 2}}, {0, 20});
  EXPECT_GT(g.clearance(45, 50), 6.0);
  const ClearanceReport rep = gto::env::trajectoryClearance(g, arc, 0.0, 1000.0);
  EXPECT_FALSE(rep.collisionFree);
  expectCertified(g, arc, 0.0, "arc");
  EXPECT_NEAR(denseMinimum(g, arc, 100000).min, -0.5, 1e-6);
  // A near miss: 0.2 m of clearance passes with margin 0.1, fails with margin 0.3.
  const Trajectory miss = makeTrajectory({{10, 52.2, 0}, {90, 52.2, 0}}, {0, 80});
  EXPECT_TRUE(gto::env::trajectoryClearance(f, miss, 0.1).collisionFree);
  EXPECT_FALSE(gto::env::trajectoryClearance(f, miss, 0.3).collisionFree);
}

TEST(ClearanceTrajectory, CollisionFreeIsNeverWrongOnRandomTrajectories) {
  gto::env::ForestParams fp;
  fp.seed = 10;
  const Forest2D f = gto::env::generateForest(fp);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int free = 0;
  for (int trial = 0; trial < 40; ++trial) {
    // Random wiggly knots with headings roughly along the chords.
    std::vector<std::array<double, 3>> st;
    std::vector<double> times;
    double x = 10 + 80 * U(rng), y = 10 + 80 * U(rng), th = 2 * M_PI * U(rng), t = 0;
    for (int k = 0; k < 4; ++k) {
      st.push_back({x, y, th});
      times.push_back(t);
      th += U(rng) - 0.5;
      x += 3 * std::cos(th);
      y += 3 * std::sin(th);
      t += 3;
    }
    const Trajectory tr = makeTrajectory(st, times);
    const double margin = 0.3;
    const ClearanceReport rep = gto::env::trajectoryClearance(f, tr, margin, 0.2);
    const Dense dense = denseMinimum(f, tr, 20000);
    if (rep.collisionFree) {
      ++free;
      EXPECT_GE(dense.min, margin) << "trial " << trial;
    }
    EXPECT_LE(rep.minClearance, dense.min + 1e-12) << "trial " << trial;
  }
  EXPECT_GT(free, 0);
  EXPECT_LT(free, 40);
}

TEST(ClearanceTrajectory, AnyHeadingAndSingleKnotsWork) {
  const Forest2D f = gto::env::generateForest(gto::env::ForestParams{});
  const Trajectory a = makeTrajectory({{5, 5, 0.7}, {20, 15, 0.2}, {30, 30, 1.4}}, {0, 18, 36});
  Trajectory b = a;
  // Far beyond gto::sincos's accurate range (and rounded there: a different trajectory, so
  // it is checked against stateAt, whose std::cos reduces exactly, not against a).
  for (auto& s : b.states) s[2] += 2 * M_PI * 1.6e13;
  expectCertified(f, a, 0.0, "moderate headings");
  expectCertified(f, b, 0.0, "huge headings");
  const Trajectory one = makeTrajectory({{30, 40, 0}}, {0});
  const ClearanceReport r1 = gto::env::trajectoryClearance(f, one);
  EXPECT_EQ(r1.samples, 1);
  EXPECT_EQ(r1.minClearance, f.clearance(30, 40));
  EXPECT_EQ(r1.collisionFree, f.clearance(30, 40) >= 0);
}

TEST(ClearanceTrajectory, RejectsBadInput) {
  const Forest2D f(Rect{0, 0, 10, 10}, {});
  const Trajectory good = makeTrajectory({{1, 1, 0}, {5, 1, 0}}, {0, 4});
  auto msg = [&](const Trajectory& t, double margin = 0.0, double step = 0.0) {
    try {
      gto::env::trajectoryClearance(f, t, margin, step);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(msg(good), "");
  EXPECT_NE(msg(Trajectory{}).find("empty"), std::string::npos);
  Trajectory t = good;
  t.times = {0};
  EXPECT_NE(msg(t).find("1 times for 2 knots"), std::string::npos);
  t = good;
  t.times = {0, 0};
  EXPECT_NE(msg(t).find("times must increase"), std::string::npos);
  t = good;
  t.states[1][2] = std::nan("");
  EXPECT_NE(msg(t).find("knot 1 is not finite"), std::string::npos);
  t = good;
  t.speed = 0;
  EXPECT_NE(msg(t).find("speed 0"), std::string::npos);
  EXPECT_NE(msg(good, -1).find("margin -1"), std::string::npos);
  EXPECT_NE(msg(good, 0, -0.5).find("maxStep -0.5"), std::string::npos);
  EXPECT_NE(msg(good, 0, std::numeric_limits<double>::infinity()).find("maxStep inf"), std::string::npos);
}

}  // namespace
