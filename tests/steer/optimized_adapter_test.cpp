// The stock-planner adapter: interpolation along certified trajectories (analytic fallback
// otherwise), the motion validator (certificates, direction, lastValid) and the objective.
#include "gto/steer/optimized_adapter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include <ompl/base/SpaceInformation.h>

#include "steer/steer_test_util.h"

namespace {

using gto::steer::BatchSteer;
using gto::steer::DubinsCarSpace;
using gto::steer::EdgeDirection;
using gto::steer::OptimizedCostObjective;
using gto::steer::OptimizedDubinsSpace;
using gto::steer::OptimizedMotionValidator;
using gto::steer::Pose;
namespace ob = ompl::base;

/// Space information over an OptimizedDubinsSpace in the forest's bounds, states valid where
/// the forest's clearance exceeds the margin.
struct Rig {
  Rig(const gto::env::Forest2D& f, double margin = 0.0) : forest(f) {
    auto cfg = gto::test::testConfig(2.0, &forest);
    cfg.margin = margin;
    steer = std::make_shared<BatchSteer>(cfg);
    space = std::make_shared<OptimizedDubinsSpace>(steer);
    ob::RealVectorBounds b(2);
    b.setLow(0, f.bounds().xmin);
    b.setLow(1, f.bounds().ymin);
    b.setHigh(0, f.bounds().xmax);
    b.setHigh(1, f.bounds().ymax);
    space->setBounds(b);
    si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([this, margin](const ob::State* s) {
      const Pose p = DubinsCarSpace::pose(s);
      return std::isfinite(p[0] + p[1] + p[2]) && si->satisfiesBounds(s) && forest.clearance(p[0], p[1]) > margin;
    });
    si->setup();
  }
  ob::State* state(const Pose& p) {
    ob::State* s = si->allocState();
    space->setPose(s, p);
    owned.push_back(s);
    return s;
  }
  ~Rig() {
    for (ob::State* s : owned) si->freeState(s);
  }
  const gto::env::Forest2D& forest;
  std::shared_ptr<BatchSteer> steer;
  std::shared_ptr<OptimizedDubinsSpace> space;
  ob::SpaceInformationPtr si;
  std::vector<ob::State*> owned;
};

double angleDiff(double a, double b) { return std::remainder(a - b, 2.0 * M_PI); }

TEST(OptimizedDubinsSpace, InterpolateFollowsTheCertifiedTrajectory) {
  const gto::env::Forest2D forest({-5, -5, 25, 15}, {{5.625, 0.0, 0.3}});
  Rig s(forest);
  ob::State* a = s.state({0, 1, 0});
  ob::State* b = s.state({14, 6, 1.2});
  ob::State* out = s.state({0, 0, 0});
  const auto e = s.space->edge(a, b);
  ASSERT_TRUE(e.cert.certified);
  for (double t : {0.1, 0.37, 0.5, 0.9}) {
    s.space->interpolate(a, b, t, out);
    const auto want = e.trajectory().stateAt(t * e.result.tf);
    const Pose got = DubinsCarSpace::pose(out);
    EXPECT_DOUBLE_EQ(got[0], want[0]) << t;
    EXPECT_DOUBLE_EQ(got[1], want[1]) << t;
    EXPECT_NEAR(angleDiff(got[2], want[2]), 0.0, 1e-12) << t;
    EXPECT_TRUE(s.si->satisfiesBounds(out));
  }
  s.space->interpolate(a, b, 0.0, out);
  EXPECT_TRUE(s.space->equalStates(out, a));
  s.space->interpolate(a, b, 1.0, out);
  EXPECT_TRUE(s.space->equalStates(out, b));
  // distance() stays the analytic Dubins length, below the optimized cost by at most the
  // transcription's error.
  const double d = s.space->distance(a, b);
  EXPECT_EQ(d, gto::steer::analyticDubinsPath({0, 1, 0}, {14, 6, 1.2}, 2.0).length());
  EXPECT_NEAR(e.result.cost, d, 2e-3 * d);
}

TEST(OptimizedDubinsSpace, InterpolateFallsBackToTheAnalyticPathForUncertifiedEdges) {
  const gto::env::Forest2D forest({-5, -5, 25, 5}, {{5.625, 0.0, 0.3}});
  Rig s(forest);
  ob::State* a = s.state({0, 0, 0});
  ob::State* b = s.state({20, 0, 0});
  ASSERT_FALSE(s.space->edge(a, b).cert.certified);  // through the tree
  DubinsCarSpace analytic(2.0);
  analytic.setBounds(s.space->getBounds());
  ob::State* got = s.state({0, 0, 0});
  ob::State* want = s.state({0, 0, 0});
  s.space->interpolate(a, b, 0.3, got);
  analytic.interpolate(a, b, 0.3, want);
  EXPECT_TRUE(s.space->equalStates(got, want));
}

TEST(OptimizedMotionValidator, AcceptsOnlyCertifiedMotionsAndReportsACertifiedLastValidState) {
  const gto::env::Forest2D forest({-5, -5, 25, 5}, {{5.625, 0.0, 0.3}});
  Rig s(forest);
  OptimizedMotionValidator mv(s.si, s.steer);
  ob::State* a = s.state({0, 0, 0});
  ob::State* b = s.state({20, 0, 0});
  ob::State* beside = s.state({20, 1, 0});
  ob::State* a1 = s.state({0, 1, 0});
  EXPECT_FALSE(mv.checkMotion(a, b));  // the spline crosses the tree between two valid knots
  EXPECT_TRUE(mv.checkMotion(a1, beside));
  // lastValid: a knot before the tree (x = 5 m at most), on the optimized straight line, and
  // a motion the validator itself accepts. Written into s2, as randomBounceMotion does.
  ob::State* target = s.state({20, 0, 0});
  std::pair<ob::State*, double> lastValid{target, -1.0};
  EXPECT_FALSE(mv.checkMotion(a, target, lastValid));
  const Pose last = DubinsCarSpace::pose(lastValid.first);
  EXPECT_GT(lastValid.second, 0.0);
  EXPECT_LE(last[0], 5.0 + 1e-9);
  EXPECT_GT(last[0], 0.5);
  EXPECT_NEAR(last[1], 0.0, 1e-9);
  EXPECT_NEAR(lastValid.second, last[0] / 20.0, 1e-9);
  EXPECT_TRUE(mv.checkMotion(a, lastValid.first));
  // Null lastValid.first: only the time is reported.
  std::pair<ob::State*, double> timeOnly{nullptr, -1.0};
  EXPECT_FALSE(mv.checkMotion(a, b, timeOnly));
  EXPECT_DOUBLE_EQ(timeOnly.second, lastValid.second);
  // An invalid end state (in the tree) fails without reaching the backend.
  ob::State* inTree = s.state({5.625, 0.1, 0});
  const auto solved = s.steer->stats().solved;
  EXPECT_FALSE(mv.checkMotion(a, inTree));
  EXPECT_EQ(s.steer->stats().solved, solved);
  EXPECT_EQ(mv.motionsChecked(), 6u);
  EXPECT_EQ(mv.motionsAccepted(), 2u);
}

TEST(OptimizedMotionValidator, ChecksTheDirectionAskedOrBoth) {
  // A corridor 6 m wide: driving east along it is fine; the edge back from the east end is
  // the obstacle-free optimum (the solver knows no obstacles), which turns around on a loop
  // reaching 2 rho = 4 m from the centre line, out of the corridor.
  const gto::env::Forest2D corridor({-1, -3, 21, 3}, {});
  Rig s(corridor);
  ob::State* west = s.state({0, 0, 0});
  ob::State* east = s.state({20, 0, 0});
  OptimizedMotionValidator asked(s.si, s.steer, EdgeDirection::kAsAsked);
  OptimizedMotionValidator both(s.si, s.steer, EdgeDirection::kBoth);
  EXPECT_TRUE(asked.checkMotion(west, east));
  EXPECT_FALSE(asked.checkMotion(east, west));
  EXPECT_FALSE(both.checkMotion(west, east));
  EXPECT_FALSE(both.checkMotion(east, west));
  // The objective agrees: finite cost one way, infinite the other, infinite for kBoth.
  OptimizedCostObjective costAsked(s.si, s.steer, EdgeDirection::kAsAsked);
  OptimizedCostObjective costBoth(s.si, s.steer, EdgeDirection::kBoth);
  EXPECT_NEAR(costAsked.motionCost(west, east).value(), 20.0, 1e-9);
  EXPECT_FALSE(costAsked.isFinite(costAsked.motionCost(east, west)));
  EXPECT_FALSE(costBoth.isFinite(costBoth.motionCost(west, east)));
  EXPECT_FALSE(costAsked.isSymmetric());
  EXPECT_TRUE(costBoth.isSymmetric());
}

TEST(OptimizedCostObjective, ChargesTheOptimizedCostAndEstimatesWithTheAnalyticLength) {
  const gto::env::Forest2D open({-30, -30, 30, 30}, {});
  Rig s(open);
  ob::State* a = s.state({0, 0, 0.3});
  ob::State* b = s.state({6, 4, 2.0});
  OptimizedCostObjective asked(s.si, s.steer);
  OptimizedCostObjective both(s.si, s.steer, EdgeDirection::kBoth);
  const auto ab = s.steer->steerOne({0, 0, 0.3}, {6, 4, 2.0});
  const auto ba = s.steer->steerOne({6, 4, 2.0}, {0, 0, 0.3});
  ASSERT_TRUE(ab.cert.certified && ba.cert.certified);
  EXPECT_EQ(asked.motionCost(a, b).value(), ab.result.cost);
  EXPECT_EQ(asked.motionCost(b, a).value(), ba.result.cost);
  EXPECT_EQ(both.motionCost(a, b).value(), std::max(ab.result.cost, ba.result.cost));
  EXPECT_EQ(both.motionCost(b, a).value(), both.motionCost(a, b).value());
  EXPECT_EQ(asked.motionCostHeuristic(a, b).value(), s.space->distance(a, b));
  EXPECT_EQ(asked.motionCost(a, a).value(), 0.0);
  EXPECT_EQ(asked.stateCost(a).value(), 0.0);
}

TEST(OptimizedAdapter, RejectsMismatchedSetups) {
  const gto::env::Forest2D open({-30, -30, 30, 30}, {});
  Rig s(open);
  EXPECT_THROW(OptimizedDubinsSpace(nullptr), std::invalid_argument);
  EXPECT_THROW(OptimizedMotionValidator(s.si, nullptr), std::invalid_argument);
  auto other = std::make_shared<BatchSteer>(gto::test::testConfig(3.0));  // rho 3, space rho 2
  EXPECT_THROW(OptimizedMotionValidator(s.si, other), std::invalid_argument);
  EXPECT_THROW(OptimizedCostObjective(s.si, other), std::invalid_argument);
}

}  // namespace
