// Stock OMPL planners (RRT*, PRM*) steered by BatchSteer through the adapter, in a small
// seeded forest on the CPU backend. Every returned path is re-checked independently: each
// consecutive pair of states is re-solved on a fresh backend in the direction of travel and
// certified directly by env::trajectoryClearance, and the car driven by the solved controls
// ends where the path says.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>

#include "gto/steer/optimized_adapter.h"
#include "steer/steer_test_util.h"

namespace {

using gto::steer::BatchSteer;
using gto::steer::DubinsCarSpace;
using gto::steer::EdgeDirection;
using gto::steer::Pose;
namespace ob = ompl::base;
namespace og = ompl::geometric;

constexpr double kMargin = 0.1;  // [m] required clearance, states and edges alike
const Pose kStart{4, 4, 0.0};
const Pose kGoal{26, 26, M_PI / 2};

struct Problem {
  explicit Problem(EdgeDirection direction) : forest(gto::test::smallForest()) {
    auto cfg = gto::test::testConfig(2.0, &forest);
    cfg.margin = kMargin;
    steer = std::make_shared<BatchSteer>(cfg);
    auto space = std::make_shared<gto::steer::OptimizedDubinsSpace>(steer);
    ob::RealVectorBounds b(2);
    b.setLow(0);
    b.setHigh(30);
    space->setBounds(b);
    si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([this](const ob::State* s) {
      const Pose p = DubinsCarSpace::pose(s);
      return std::isfinite(p[0] + p[1] + p[2]) && si->satisfiesBounds(s) &&
             forest.clearance(p[0], p[1]) > kMargin;
    });
    si->setMotionValidator(std::make_shared<gto::steer::OptimizedMotionValidator>(si, steer, direction));
    si->setup();
    pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::ScopedState<> start(si), goal(si);
    space->setPose(start.get(), kStart);
    space->setPose(goal.get(), kGoal);
    pdef->setStartAndGoalStates(start, goal);
    auto objective = std::make_shared<gto::steer::OptimizedCostObjective>(si, steer, direction);
    // Any exact solution will do: stop at the first (keeps CI fast; the re-check is the point).
    objective->setCostThreshold(objective->infiniteCost());
    pdef->setOptimizationObjective(objective);
  }

  gto::env::Forest2D forest;
  std::shared_ptr<BatchSteer> steer;
  ob::SpaceInformationPtr si;
  ob::ProblemDefinitionPtr pdef;
};

/// Re-checks every edge of the path in its direction of travel; returns the summed cost.
double recheckPath(const Problem& p, const og::PathGeometric& path) {
  const auto& cfg = p.steer->config();
  EXPECT_GE(path.getStateCount(), 2u);
  const Pose first = DubinsCarSpace::pose(path.getState(0));
  const Pose last = DubinsCarSpace::pose(path.getState(path.getStateCount() - 1));
  EXPECT_TRUE(gto::steer::sameDubinsPose(first, kStart, cfg.car.rho));
  EXPECT_TRUE(gto::steer::sameDubinsPose(last, kGoal, cfg.car.rho));
  double cost = 0;
  for (std::size_t i = 0; i + 1 < path.getStateCount(); ++i) {
    const Pose a = DubinsCarSpace::pose(path.getState(i)), b = DubinsCarSpace::pose(path.getState(i + 1));
    EXPECT_GT(p.forest.clearance(b[0], b[1]), kMargin) << "state " << i + 1;
    // RRT* may add a state twice (the goal-biased extension from the same node gives the
    // same state; the copy then hangs off the original at zero cost): no motion to check.
    if (gto::steer::sameDubinsPose(a, b, cfg.car.rho)) continue;
    const gto::test::EdgeRecheck r = gto::test::recheckEdge(a, b, cfg.car, cfg.solve, p.forest, kMargin);
    EXPECT_TRUE(r.converged) << "edge " << i;
    EXPECT_LE(r.maxDefect, p.steer->defectTol()) << "edge " << i;
    EXPECT_TRUE(r.collisionFree) << "edge " << i << ": certified clearance " << r.minClearance;
    // The collocation spline is a model of the car: driving the solved turn rates must end
    // near the goal (N = 16 intervals: a few millimetres per edge).
    EXPECT_LT(r.rk4EndError, 0.02) << "edge " << i;
    cost += r.cost;
  }
  return cost;
}

TEST(OmplPlannersWithBatchSteer, RrtStarFindsACertifiedPathInASmallForest) {
  // LOG_ERROR: RRT* warns that the space is asymmetric, which is the point here.
  gto::test::ScopedOmplLogLevel quiet(ompl::msg::LOG_ERROR);
  gto::test::reseedOmpl(gto::test::kSteerSeed);
  Problem p(EdgeDirection::kAsAsked);  // RRT* drives every edge parent -> child, as asked
  auto planner = std::make_shared<og::RRTstar>(p.si);
  planner->setRange(12.0);
  planner->setGoalBias(0.2);
  // OMPL picks NearestNeighborsSqrtApprox for a non-metric space; its nearest() looks at
  // about sqrt(n) states, so goal-biased extensions kept starting from a far node and the
  // tree needed several times the edges. Exact search costs nothing next to one solve.
  planner->setNearestNeighbors<ompl::NearestNeighborsLinear>();
  planner->setProblemDefinition(p.pdef);
  planner->setup();
  const ob::PlannerStatus status = planner->ob::Planner::solve(10.0);
  ASSERT_EQ(status, ob::PlannerStatus::EXACT_SOLUTION) << status.asString();
  const auto& path = *p.pdef->getSolutionPath()->as<og::PathGeometric>();
  const double cost = recheckPath(p, path);
  // The planner's own cost is the sum of the same edges' optimized costs.
  EXPECT_NEAR(path.cost(p.pdef->getOptimizationObjective()).value(), cost, 1e-9 * cost);
  const auto s = p.steer->stats();
  EXPECT_GT(s.cacheHits, 0u);  // checkMotion after motionCost, rewiring: cached, not re-solved
  RecordProperty("edges_solved", static_cast<int>(s.solved));
  RecordProperty("path_states", static_cast<int>(path.getStateCount()));
}

TEST(OmplPlannersWithBatchSteer, PrmStarFindsACertifiedPathWithBothDirectionsChecked) {
  // PRM* logs its progress at LOG_INFO; only errors matter here.
  gto::test::ScopedOmplLogLevel quiet(ompl::msg::LOG_ERROR);
  gto::test::reseedOmpl(gto::test::kSteerSeed);
  // PRM*'s roadmap is undirected and its path may drive an edge either way: kBoth certifies
  // both directions of every roadmap edge (and charges the larger cost).
  Problem p(EdgeDirection::kBoth);
  auto planner = std::make_shared<og::PRMstar>(p.si);
  planner->setProblemDefinition(p.pdef);
  planner->setup();
  const ob::PlannerStatus status = planner->ob::Planner::solve(10.0);
  ASSERT_EQ(status, ob::PlannerStatus::EXACT_SOLUTION) << status.asString();
  const auto& path = *p.pdef->getSolutionPath()->as<og::PathGeometric>();
  const double cost = recheckPath(p, path);
  // Charged the larger direction of each edge: an upper bound on the driven cost.
  EXPECT_GE(path.cost(p.pdef->getOptimizationObjective()).value(), cost - 1e-9 * cost);
  RecordProperty("edges_solved", static_cast<int>(p.steer->stats().solved));
  RecordProperty("path_states", static_cast<int>(path.getStateCount()));
}

}  // namespace
