// BatchPRMstar and BatchRRTstar in a small seeded forest on the serial CPU backend. Every
// returned path is re-checked independently of the planner: its dense states for clearance
// (env::Forest2D::clearance) and forward motion at turning radius >= rho, and its edges
// (between the roadmap or tree vertices the path passes through) re-solved on a fresh serial
// backend, certified by env::trajectoryClearance directly, and driven by RK4.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <ompl/base/PlannerData.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Exception.h>

#include "gto/colloc/backend.h"
#include "gto/env/forest.h"
#include "gto/steer/batch_steer.h"
#include "gto/steer/dubins_space.h"
#include "planners/batch_prm.h"
#include "planners/batch_rrtstar.h"
#include "steer/steer_test_util.h"

namespace {

using gto::steer::BatchSteer;
using gto::steer::DubinsCarSpace;
using gto::steer::Pose;
namespace ob = ompl::base;
namespace og = ompl::geometric;

constexpr double kRho = 3.0;     // [m]
constexpr double kMargin = 0.2;  // [m] required clearance of states and edges
constexpr unsigned kSeed = 20260502u;
const Pose kStart{5, 5, 0.0};
const Pose kGoal{35, 35, M_PI / 2};

/// 40 m x 40 m, 12 trees of radius 1..2.5 m, clearings of 4 m at the start and the goal.
gto::env::Forest2D testForest() {
  gto::env::ForestParams p;
  p.bounds = {0, 0, 40, 40};
  p.trees = 12;
  p.minRadius = 1.0;
  p.maxRadius = 2.5;
  p.clearStart = {kStart[0], kStart[1]};
  p.clearGoal = {kGoal[0], kGoal[1]};
  p.clearRadius = 4.0;
  p.seed = 11;
  return gto::env::generateForest(p);
}

/// N = 16, the analytic Dubins path as the only start: the planners' default kind of solve.
gto::SolveOptions solveOptions() {
  gto::SolveOptions o;
  o.intervals = 16;
  o.starts = 0;
  o.dubinsWarmStart = true;
  return o;
}

/// The problem: forest, steering, SpaceInformation (clearance >= margin, plus an optional
/// extra constraint that BatchSteer does not know of) and start/goal.
struct Problem {
  explicit Problem(std::function<bool(const Pose&)> extraValid = nullptr)
      : forest(testForest()), extra(std::move(extraValid)) {
    gto::steer::BatchSteerConfig cfg;
    cfg.backend = "serial";
    cfg.solve = solveOptions();
    cfg.car.rho = kRho;
    cfg.forest = &forest;
    cfg.margin = kMargin;
    steer = std::make_shared<BatchSteer>(cfg);
    space = std::make_shared<DubinsCarSpace>(kRho);
    ob::RealVectorBounds b(2);
    b.setLow(0);
    b.setHigh(40);
    space->setBounds(b);
    si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker([this](const ob::State* s) { return valid(DubinsCarSpace::pose(s)); });
    si->setup();
    pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::ScopedState<> start(si), goal(si);
    space->setPose(start.get(), kStart);
    space->setPose(goal.get(), kGoal);
    pdef->setStartAndGoalStates(start, goal);
  }
  Problem(const Problem&) = delete;
  Problem& operator=(const Problem&) = delete;

  bool valid(const Pose& p) const {
    return std::isfinite(p[0] + p[1] + p[2]) && forest.clearance(p[0], p[1]) >= kMargin && (!extra || extra(p));
  }

  gto::env::Forest2D forest;
  std::function<bool(const Pose&)> extra;
  std::shared_ptr<BatchSteer> steer;
  std::shared_ptr<DubinsCarSpace> space;
  ob::SpaceInformationPtr si;
  ob::ProblemDefinitionPtr pdef;
};

/// Stops after `rounds` rounds of the planner (deterministic, unlike a time budget), or after
/// a generous time limit that only a broken planner reaches.
template <typename PlannerT>
ob::PlannerTerminationCondition afterRounds(const PlannerT& planner, std::size_t rounds) {
  return ob::plannerOrTerminationCondition(
      ob::timedPlannerTerminationCondition(60.0),
      ob::PlannerTerminationCondition([&planner, rounds] { return planner.rounds().size() >= rounds; }));
}

/// Wraps an angle to [-pi, pi).
double wrap(double a) { return std::remainder(a, 2 * M_PI); }

/// Re-checks the problem's solution path independently of the planner; returns the sum of
/// the re-solved edge costs.
double recheckSolution(const Problem& p, const ob::Planner& planner, double pathStep) {
  const auto& path = *p.pdef->getSolutionPath()->as<og::PathGeometric>();
  const std::size_t n = path.getStateCount();
  EXPECT_GE(n, 2u);
  if (n < 2) return 0;
  std::vector<Pose> poses(n);
  for (std::size_t i = 0; i < n; ++i) poses[i] = DubinsCarSpace::pose(path.getState(i));
  EXPECT_EQ(poses.front(), DubinsCarSpace::pose(p.pdef->getStartState(0)));
  EXPECT_TRUE(gto::steer::sameDubinsPose(poses.back(), kGoal, kRho));

  // 1. Dense states: clearance, and consecutive states consistent with forward motion at
  // turning radius >= rho: steps at most path_step, heading change at most step / rho, the
  // chord along the mean heading (a reversing car would be pi off). The 1% and 0.05 rad
  // allow for the N = 16 transcription (measured: 0.2% and 0.013 rad).
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_TRUE(p.valid(poses[i])) << "state " << i << " (" << poses[i][0] << ", " << poses[i][1] << ")";
    if (i == 0) continue;
    const Pose& a = poses[i - 1];
    const Pose& b = poses[i];
    const double chord = std::hypot(b[0] - a[0], b[1] - a[1]);
    EXPECT_LE(chord, 1.05 * pathStep) << "state " << i;
    if (chord < 1e-9) continue;
    const double turn = wrap(b[2] - a[2]);
    EXPECT_LE(std::abs(turn), 1.01 * chord / kRho + 1e-9) << "state " << i;
    EXPECT_LE(std::abs(wrap(std::atan2(b[1] - a[1], b[0] - a[0]) - (a[2] + turn / 2))), 0.05) << "state " << i;
  }

  // 2. The path's vertices (states equal to the planner's vertices, which it writes exactly at
  // the joints) and the edges between them, re-solved in the direction of travel.
  ob::PlannerData data(p.si);
  planner.getPlannerData(data);
  std::set<Pose> vertexPoses;
  for (unsigned i = 0; i < data.numVertices(); ++i) vertexPoses.insert(DubinsCarSpace::pose(data.getVertex(i).getState()));
  std::vector<std::size_t> joints;
  for (std::size_t i = 0; i < n; ++i)
    if (vertexPoses.count(poses[i]) != 0) joints.push_back(i);
  EXPECT_GE(joints.size(), 2u);
  EXPECT_EQ(joints.front(), 0u);
  EXPECT_EQ(joints.back(), n - 1);
  const auto& cfg = p.steer->config();
  gto::CpuSerialBackend fresh;
  const std::vector<gto::DubinsCar> cars{cfg.car};
  double cost = 0;
  for (std::size_t j = 0; j + 1 < joints.size(); ++j) {
    const Pose& a = poses[joints[j]];
    const Pose& b = poses[joints[j + 1]];
    const gto::test::EdgeRecheck r = gto::test::recheckEdge(a, b, cfg.car, cfg.solve, p.forest, kMargin);
    EXPECT_TRUE(r.converged) << "edge " << j;
    EXPECT_LE(r.maxDefect, p.steer->defectTol()) << "edge " << j;
    EXPECT_TRUE(r.collisionFree) << "edge " << j << ": certified clearance " << r.minClearance;
    EXPECT_LT(r.rk4EndError, 0.02) << "edge " << j;
    cost += r.cost;
    // The states between the joints are the optimized trajectory's, not the analytic path's.
    gto::EdgeQuery q;
    q.start = a;
    q.goal = b;
    const std::vector<gto::EdgeResult> res = fresh.solve(std::vector<gto::EdgeQuery>{q}, cars, cfg.solve);
    const double dt = pathStep / cfg.car.speed;
    for (std::size_t i = joints[j] + 1; i < joints[j + 1]; ++i) {
      const auto s = res[0].trajectory.stateAt(static_cast<double>(i - joints[j]) * dt);
      EXPECT_NEAR(s[0], poses[i][0], 1e-9) << "state " << i;
      EXPECT_NEAR(s[1], poses[i][1], 1e-9) << "state " << i;
      EXPECT_NEAR(wrap(s[2] - poses[i][2]), 0.0, 1e-9) << "state " << i;
    }
  }
  return cost;
}

/// The planner's bestTrajectories(): the exact optimized edges of its best path, start to
/// goal, joined at the vertices, with durations that add up to the reported cost.
void checkBestTrajectories(const std::vector<gto::Trajectory>& edges, double cost, double speed) {
  ASSERT_FALSE(edges.empty());
  double length = 0;
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const gto::Trajectory& t = edges[k];
    ASSERT_GE(t.states.size(), 2u) << "edge " << k;
    EXPECT_EQ(t.times.size(), t.states.size()) << "edge " << k;
    EXPECT_EQ(t.controls.size(), t.states.size()) << "edge " << k;
    EXPECT_EQ(t.times.front(), 0.0) << "edge " << k;
    length += speed * t.times.back();
    if (k + 1 < edges.size()) {
      const auto &a = t.states.back(), &b = edges[k + 1].states.front();
      EXPECT_NEAR(a[0], b[0], 1e-9) << "joint " << k;
      EXPECT_NEAR(a[1], b[1], 1e-9) << "joint " << k;
      EXPECT_NEAR(std::remainder(a[2] - b[2], 2 * M_PI), 0.0, 1e-9) << "joint " << k;
    }
  }
  const auto &s = edges.front().states.front(), &g = edges.back().states.back();
  EXPECT_NEAR(s[0], kStart[0], 1e-9);
  EXPECT_NEAR(s[1], kStart[1], 1e-9);
  EXPECT_NEAR(g[0], kGoal[0], 1e-9);
  EXPECT_NEAR(g[1], kGoal[1], 1e-9);
  EXPECT_NEAR(length, cost, 1e-9 * cost);  // the length objective: cost = v t_f per edge
}

/// The solution is an OptimizedPath: its length is the cost, check() passes, and both become
/// PathGeometric's once a state is changed; an invalid state fails check().
void checkOptimizedPath(const Problem& p, double cost) {
  auto* path = dynamic_cast<gto::planners::OptimizedPath*>(p.pdef->getSolutionPath().get());
  ASSERT_NE(path, nullptr);
  EXPECT_TRUE(path->sealed());
  EXPECT_NEAR(path->length(), cost, 1e-9 * cost);
  EXPECT_TRUE(path->check());
  gto::planners::OptimizedPath copy = *path;  // the same states, still sealed
  EXPECT_TRUE(copy.sealed());
  // Move one interior state onto a tree: no longer the planner's states, and not valid.
  ob::State* s = copy.getState(copy.getStateCount() / 2);
  const auto& tree = p.forest.trees().front();
  p.space->setPose(s, {tree.x, tree.y, 0.0});
  EXPECT_FALSE(copy.sealed());
  EXPECT_EQ(copy.length(), copy.og::PathGeometric::length());
  EXPECT_FALSE(copy.check());
}

/// The analytic Dubins length start -> goal: no path of the car is shorter.
double lowerBound(const Problem& p) {
  ob::ScopedState<> s(p.si), g(p.si);
  p.space->setPose(s.get(), kStart);
  p.space->setPose(g.get(), kGoal);
  return p.space->distance(s.get(), g.get());
}

/// The edges of planner data, as (from pose, to pose, cost).
struct DataEdge {
  Pose from, to;
  double cost;
};
std::vector<DataEdge> dataEdges(const ob::PlannerData& data) {
  std::vector<DataEdge> out;
  for (unsigned i = 0; i < data.numVertices(); ++i) {
    std::vector<unsigned> to;
    data.getEdges(i, to);
    for (unsigned j : to) {
      ob::Cost c;
      EXPECT_TRUE(data.getEdgeWeight(i, j, &c));
      out.push_back({DubinsCarSpace::pose(data.getVertex(i).getState()), DubinsCarSpace::pose(data.getVertex(j).getState()),
                     c.value()});
    }
  }
  return out;
}

/// Every edge costs at least its own direction's Dubins lower bound (a directed graph: the
/// reverse direction's bound differs), and the roadmap holds one-way edges.
void checkDirectedEdges(const std::vector<DataEdge>& edges) {
  std::set<std::pair<Pose, Pose>> present;
  for (const DataEdge& e : edges) {
    const double lb = gto::steer::analyticDubinsPath(e.from, e.to, kRho).length();
    EXPECT_GE(e.cost, lb * (1 - 1e-6));
    present.insert({e.from, e.to});
  }
  std::size_t oneWay = 0;
  for (const DataEdge& e : edges) oneWay += present.count({e.to, e.from}) == 0 ? 1 : 0;
  EXPECT_GT(oneWay, 0u);
}

// ---- BatchPRMstar --------------------------------------------------------------------------------

TEST(BatchPRMstar, SolvesASmallForestWithACertifiedPathAndNonIncreasingCost) {
  gto::test::ScopedOmplLogLevel quiet(ompl::msg::LOG_WARN);
  gto::test::reseedOmpl(kSeed);
  Problem p;
  auto planner = std::make_shared<gto::planners::BatchPRMstar>(p.si, p.steer);
  planner->setInitialSamples(15);
  planner->setProblemDefinition(p.pdef);
  planner->setup();
  const ob::PlannerStatus status = planner->solve(afterRounds(*planner, 3));
  ASSERT_EQ(status, ob::PlannerStatus::EXACT_SOLUTION) << status.asString();
  EXPECT_TRUE(p.pdef->hasExactSolution());
  ASSERT_EQ(planner->rounds().size(), 3u);

  // One steer() call per round, with every candidate of the round in it.
  const auto stats = p.steer->stats();
  EXPECT_EQ(stats.calls, planner->rounds().size());
  std::size_t candidates = 0;
  for (const auto& r : planner->rounds()) candidates += r.candidateEdges;
  EXPECT_EQ(stats.edges, candidates);
  EXPECT_EQ(planner->rounds()[0].samples, 15u);
  EXPECT_EQ(planner->rounds()[1].samples, 30u);  // doubled
  EXPECT_EQ(planner->rounds()[2].samples, 60u);

  // Best cost per round never increases, and the rounds did improve it on this problem.
  const auto& rounds = planner->rounds();
  for (std::size_t i = 1; i < rounds.size(); ++i) EXPECT_LE(rounds[i].bestCost, rounds[i - 1].bestCost) << "round " << i;
  EXPECT_LT(rounds.back().bestCost, rounds.front().bestCost);

  // The reported cost is the planner's best and the sum of the re-solved edge costs.
  const double cost = planner->bestCost();
  EXPECT_EQ(cost, rounds.back().bestCost);
  EXPECT_EQ(p.pdef->getSolutions().front().cost_.value(), cost);
  const double recheckedCost = recheckSolution(p, *planner, planner->getPathStep());
  EXPECT_NEAR(recheckedCost, cost, 1e-9 * cost);
  EXPECT_GE(cost, lowerBound(p) * (1 - 1e-6));
  checkBestTrajectories(planner->bestTrajectories(), cost, p.steer->car().speed);
  checkOptimizedPath(p, cost);

  // Planner data: the start and goal tagged, every certified edge directed with its cost.
  ob::PlannerData data(p.si);
  planner->getPlannerData(data);
  EXPECT_EQ(data.numStartVertices(), 1u);
  EXPECT_EQ(data.numGoalVertices(), 1u);
  EXPECT_EQ(data.numVertices(), rounds.back().vertices);
  const std::vector<DataEdge> edges = dataEdges(data);
  EXPECT_EQ(edges.size(), rounds.back().edges);
  checkDirectedEdges(edges);
  RecordProperty("best_cost", std::to_string(cost));
  RecordProperty("edges_solved", static_cast<int>(stats.solved));
}

TEST(BatchPRMstar, OnceAPathExistsRoundsSampleOnlyWhereABetterPathCanPass) {
  gto::test::ScopedOmplLogLevel quiet(ompl::msg::LOG_WARN);
  gto::test::reseedOmpl(kSeed);
  Problem p;
  auto planner = std::make_shared<gto::planners::BatchPRMstar>(p.si, p.steer);
  planner->setInitialSamples(15);
  planner->setProblemDefinition(p.pdef);
  planner->setup();
  ASSERT_EQ(planner->solve(afterRounds(*planner, 4)), ob::PlannerStatus::EXACT_SOLUTION);
  const auto& rounds = planner->rounds();
  ASSERT_EQ(rounds.size(), 4u);
  ob::PlannerData data(p.si);
  planner->getPlannerData(data);
  // Vertex ids are PlannerData's indices: the start (0) and the goal (1) are added first.
  ASSERT_EQ(data.numVertices(), rounds.back().vertices);
  gto::planners::detail::InformedSampler bound(p.si, kRho, {kStart}, kGoal, planner->getHeuristicFactor());
  std::size_t informedRounds = 0, pruned = 0;
  for (std::size_t r = 1; r < rounds.size(); ++r) {
    const double c = rounds[r - 1].bestCost;
    EXPECT_EQ(rounds[r].informed, std::isfinite(c)) << "round " << r;
    if (!rounds[r].informed) continue;
    ++informedRounds;
    pruned += rounds[r].pruned;
    EXPECT_EQ(rounds[r].pathSamples, static_cast<std::size_t>(std::floor(0.5 * double(rounds[r].samples))));
    for (std::size_t id = rounds[r - 1].vertices; id < rounds[r].vertices; ++id) {
      const Pose q = DubinsCarSpace::pose(data.getVertex(static_cast<unsigned>(id)).getState());
      EXPECT_LT(bound.bound(q), c) << "round " << r << ", vertex " << id;
    }
  }
  EXPECT_GE(informedRounds, 2u);
  EXPECT_GT(pruned, 0u);  // some candidates could not beat the path and were not solved
  EXPECT_EQ(rounds[0].pathSamples, 0u);
  const double cost = planner->bestCost();
  EXPECT_NEAR(recheckSolution(p, *planner, planner->getPathStep()), cost, 1e-9 * cost);
}

TEST(BatchPRMstar, AContinuedSolveKeepsTheRoadmapAndClearForgetsIt) {
  gto::test::ScopedOmplLogLevel quiet(ompl::msg::LOG_WARN);
  gto::test::reseedOmpl(kSeed);
  Problem p;
  gto::planners::BatchPRMstar planner(p.si, p.steer);
  planner.setInitialSamples(20);
  planner.setProblemDefinition(p.pdef);
  ASSERT_EQ(planner.solve(afterRounds(planner, 1)), ob::PlannerStatus::EXACT_SOLUTION);
  const std::size_t vertices = planner.rounds().back().vertices;
  ASSERT_EQ(planner.solve(afterRounds(planner, 2)), ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_EQ(planner.rounds()[1].vertices, vertices + 40);  // grown, start and goal not re-added
  EXPECT_LE(planner.rounds()[1].bestCost, planner.rounds()[0].bestCost);
  EXPECT_FALSE(planner.bestTrajectories().empty());
  planner.clear();
  EXPECT_TRUE(planner.rounds().empty());
  EXPECT_TRUE(std::isinf(planner.bestCost()));
  EXPECT_TRUE(planner.bestTrajectories().empty());
  ob::PlannerData data(p.si);
  planner.getPlannerData(data);
  EXPECT_EQ(data.numVertices(), 0u);
}

TEST(BatchPlanners, ANewGoalStartsOver) {
  gto::test::ScopedOmplLogLevel quiet(ompl::msg::LOG_WARN);
  gto::test::reseedOmpl(kSeed);
  Problem p;
  const Pose otherGoal{35, 8, M_PI / 2};
  ASSERT_TRUE(p.valid(otherGoal));
  gto::planners::BatchPRMstar prm(p.si, p.steer);
  prm.setInitialSamples(20);
  gto::planners::BatchRRTstar rrt(p.si, p.steer);
  rrt.setBatchSize(24);
  const auto firstSolution = [&] { return p.pdef->hasExactSolution(); };
  for (ob::Planner* planner : {static_cast<ob::Planner*>(&prm), static_cast<ob::Planner*>(&rrt)}) {
    p.pdef->clearSolutionPaths();
    ob::ScopedState<> goal(p.si);
    p.space->setPose(goal.get(), kGoal);
    p.pdef->setGoalState(goal);
    planner->setProblemDefinition(p.pdef);
    const auto ptc = [&] { return ob::plannerOrTerminationCondition(ob::timedPlannerTerminationCondition(60.0),
                                                                     ob::PlannerTerminationCondition(firstSolution)); };
    ASSERT_EQ(planner->solve(ptc()), ob::PlannerStatus::EXACT_SOLUTION) << planner->getName();
    // The same problem with another goal: the start states are used again, the solution ends
    // at the new goal.
    p.pdef->clearSolutionPaths();
    p.space->setPose(goal.get(), otherGoal);
    p.pdef->setGoalState(goal);
    ASSERT_EQ(planner->solve(ptc()), ob::PlannerStatus::EXACT_SOLUTION) << planner->getName();
    const auto& path = *p.pdef->getSolutionPath()->as<og::PathGeometric>();
    EXPECT_EQ(DubinsCarSpace::pose(path.getState(0)), kStart) << planner->getName();
    EXPECT_TRUE(gto::steer::sameDubinsPose(DubinsCarSpace::pose(path.getState(path.getStateCount() - 1)), otherGoal,
                                           kRho))
        << planner->getName();
  }
}

TEST(BatchPRMstar, HonoursTheSpaceInformationBeyondBatchSteersForest) {
  gto::test::ScopedOmplLogLevel quiet(ompl::msg::LOG_WARN);
  gto::test::reseedOmpl(kSeed);
  // A wall BatchSteer's forest does not know: x in [19, 21] is invalid below y = 33. Edges
  // through it are certified by BatchSteer but must not be used.
  Problem p([](const Pose& q) { return !(q[0] >= 19 && q[0] <= 21 && q[1] <= 33); });
  gto::planners::BatchPRMstar planner(p.si, p.steer);
  planner.setInitialSamples(60);
  planner.setProblemDefinition(p.pdef);
  ASSERT_EQ(planner.solve(afterRounds(planner, 1)), ob::PlannerStatus::EXACT_SOLUTION);
  const auto& path = *p.pdef->getSolutionPath()->as<og::PathGeometric>();
  for (std::size_t i = 0; i < path.getStateCount(); ++i)
    EXPECT_TRUE(p.valid(DubinsCarSpace::pose(path.getState(i)))) << "state " << i;
  // The check mattered: BatchSteer certified edges through the wall that were dropped.
  EXPECT_GT(planner.rounds().front().denseRejected, 0u);
}

// ---- BatchRRTstar --------------------------------------------------------------------------------

TEST(BatchRRTstar, SolvesASmallForestWithACertifiedPathAndRewiring) {
  gto::test::ScopedOmplLogLevel quiet(ompl::msg::LOG_WARN);
  gto::test::reseedOmpl(kSeed);
  Problem p;
  auto planner = std::make_shared<gto::planners::BatchRRTstar>(p.si, p.steer);
  planner->setBatchSize(24);
  planner->setProblemDefinition(p.pdef);
  planner->setup();
  EXPECT_GT(planner->getRange(), 0.0);  // set by setup()
  const ob::PlannerStatus status = planner->solve(afterRounds(*planner, 10));
  ASSERT_EQ(status, ob::PlannerStatus::EXACT_SOLUTION) << status.asString();
  EXPECT_TRUE(p.pdef->hasExactSolution());
  const auto& rounds = planner->rounds();
  ASSERT_EQ(rounds.size(), 10u);

  // One steer() call for parents and goal connections, one for rewiring (when any).
  std::size_t calls = 0, edges = 0, rewired = 0;
  for (const auto& r : rounds) {
    calls += 1 + (r.rewireEdges > 0 ? 1 : 0);
    edges += r.parentEdges + r.rewireEdges;
    rewired += r.rewired;
    EXPECT_LE(r.tentative, planner->getBatchSize());
  }
  const auto stats = p.steer->stats();
  EXPECT_EQ(stats.calls, calls);
  EXPECT_EQ(stats.edges, edges);
  EXPECT_GT(rewired, 0u);
  for (std::size_t i = 1; i < rounds.size(); ++i) EXPECT_LE(rounds[i].bestCost, rounds[i - 1].bestCost) << "round " << i;

  const double cost = planner->bestCost();
  EXPECT_EQ(p.pdef->getSolutions().front().cost_.value(), cost);
  const double recheckedCost = recheckSolution(p, *planner, planner->getPathStep());
  EXPECT_NEAR(recheckedCost, cost, 1e-9 * cost);
  EXPECT_GE(cost, lowerBound(p) * (1 - 1e-6));
  checkBestTrajectories(planner->bestTrajectories(), cost, p.steer->car().speed);
  checkOptimizedPath(p, cost);

  // Planner data: a tree (one in-edge per non-root node) plus goal connections into the goal.
  ob::PlannerData data(p.si);
  planner->getPlannerData(data);
  EXPECT_EQ(data.numStartVertices(), 1u);
  EXPECT_EQ(data.numGoalVertices(), 1u);
  EXPECT_EQ(data.numVertices(), rounds.back().nodes + 1);
  std::vector<unsigned> inDegree(data.numVertices(), 0);
  for (unsigned i = 0; i < data.numVertices(); ++i) {
    std::vector<unsigned> to;
    data.getEdges(i, to);
    for (unsigned j : to) ++inDegree[j];
  }
  const unsigned goalIndex = data.getGoalIndex(0);
  for (unsigned i = 0; i < data.numVertices(); ++i) {
    if (i == goalIndex) EXPECT_GE(inDegree[i], 1u);
    else if (data.isStartVertex(i)) EXPECT_EQ(inDegree[i], 0u);
    else EXPECT_EQ(inDegree[i], 1u) << "vertex " << i;
  }
  checkDirectedEdges(dataEdges(data));
  RecordProperty("best_cost", std::to_string(cost));
  RecordProperty("edges_solved", static_cast<int>(stats.solved));
}

TEST(BatchRRTstar, HonoursTheSpaceInformationBeyondBatchSteersForest) {
  gto::test::ScopedOmplLogLevel quiet(ompl::msg::LOG_WARN);
  gto::test::reseedOmpl(kSeed);
  Problem p([](const Pose& q) { return !(q[0] >= 19 && q[0] <= 21 && q[1] <= 33); });
  gto::planners::BatchRRTstar planner(p.si, p.steer);
  planner.setBatchSize(24);
  planner.setProblemDefinition(p.pdef);
  // Any exact solution will do here: stop at the first.
  p.pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(p.si));
  p.pdef->getOptimizationObjective()->setCostThreshold(ob::Cost(std::numeric_limits<double>::infinity()));
  ASSERT_EQ(planner.solve(afterRounds(planner, 40)), ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_LT(planner.rounds().size(), 40u);  // stopped by the objective's threshold
  const auto& path = *p.pdef->getSolutionPath()->as<og::PathGeometric>();
  for (std::size_t i = 0; i < path.getStateCount(); ++i)
    EXPECT_TRUE(p.valid(DubinsCarSpace::pose(path.getState(i)))) << "state " << i;
  std::size_t rejected = 0;
  for (const auto& r : planner.rounds()) rejected += r.denseRejected;
  EXPECT_GT(rejected, 0u);
}

// ---- Both ----------------------------------------------------------------------------------------

TEST(BatchPlanners, DubinsNeighborsAreTheExactKNearestByTheLowerBound) {
  // The grid-filtered search against brute force, both directions, over clustered poses (so
  // that Euclidean and Dubins rankings differ a lot), with two far-flung poses (the grid's
  // cells then outnumber the poses: the search must scan, not walk the empty cells).
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> pos(0, 40), heading(-M_PI, M_PI), jitter(-1, 1);
  gto::planners::detail::DubinsNeighbors nn(kRho);
  std::vector<Pose> poses;
  for (int i = 0; i < 400; ++i) {
    Pose p{pos(rng), pos(rng), heading(rng)};
    if (i % 4 == 1) p = {poses.back()[0] + jitter(rng), poses.back()[1] + jitter(rng), heading(rng)};
    poses.push_back(p);
    nn.add(p);
  }
  nn.add(poses[7]);  // a duplicate pose: never its own neighbour
  poses.push_back(poses[7]);
  for (const Pose& far : {Pose{1e6, -3e5, 1.0}, Pose{-2e5, 7e5, -2.0}}) {
    nn.add(far);
    poses.push_back(far);
  }
  std::vector<gto::planners::detail::Neighbor> out, in;
  for (int q = 0; q < 60; ++q) {
    Pose query = q % 3 == 0 ? poses[static_cast<std::size_t>(q)] : Pose{pos(rng), pos(rng), heading(rng)};
    if (q >= 58) query = poses[poses.size() - 1 - static_cast<std::size_t>(q - 58)];  // from a far-flung pose
    const std::size_t k = 1 + static_cast<std::size_t>(q % 12);
    nn.nearest(query, k, k + 2, &out, &in);
    std::vector<double> bruteOut, bruteIn;
    for (const Pose& p : poses) {
      if (gto::steer::sameDubinsPose(query, p, kRho)) continue;
      bruteOut.push_back(gto::steer::analyticDubinsPath(query, p, kRho).length());
      bruteIn.push_back(gto::steer::analyticDubinsPath(p, query, kRho).length());
    }
    std::sort(bruteOut.begin(), bruteOut.end());
    std::sort(bruteIn.begin(), bruteIn.end());
    ASSERT_EQ(out.size(), k);
    ASSERT_EQ(in.size(), k + 2);
    for (std::size_t i = 0; i < k; ++i) EXPECT_EQ(out[i].bound, bruteOut[i]) << "query " << q << ", out " << i;
    for (std::size_t i = 0; i < k + 2; ++i) EXPECT_EQ(in[i].bound, bruteIn[i]) << "query " << q << ", in " << i;
    for (const auto& n : out) EXPECT_EQ(n.bound, gto::steer::analyticDubinsPath(query, nn.pose(n.id), kRho).length());
  }
}

/// Sets every parameter to `value` through params() and reads it back through the getter
/// (via params()) as the same number.
void expectRoundTrip(ob::Planner& planner, const std::string& name, const std::string& value) {
  ASSERT_TRUE(planner.params().hasParam(name)) << name;
  EXPECT_TRUE(planner.params().setParam(name, value)) << name;
  std::string back;
  ASSERT_TRUE(planner.params().getParam(name, back));
  EXPECT_DOUBLE_EQ(std::stod(back), std::stod(value)) << name;
}

/// An invalid value is refused (setParam false) and the old one kept.
void expectRefused(ob::Planner& planner, const std::string& name, const std::string& bad) {
  std::string before, after;
  ASSERT_TRUE(planner.params().getParam(name, before));
  gto::test::ScopedOmplLogLevel quiet(ompl::msg::LOG_NONE);  // the refusal is logged as a warning
  EXPECT_FALSE(planner.params().setParam(name, bad)) << name << " = " << bad;
  ASSERT_TRUE(planner.params().getParam(name, after));
  EXPECT_EQ(after, before) << name << " = " << bad;
}

TEST(BatchPlanners, DubinsNeighborsAnswerConcurrentQueriesAsSerialOnes) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> pos(0, 100), heading(-M_PI, M_PI);
  gto::planners::detail::DubinsNeighbors nn(5.0);
  for (int i = 0; i < 3000; ++i) nn.add({pos(rng), pos(rng), heading(rng)});
  constexpr std::size_t kQueries = 400;
  std::vector<Pose> queries;
  for (std::size_t i = 0; i < kQueries; ++i) queries.push_back({pos(rng), pos(rng), heading(rng)});
  std::vector<std::vector<gto::planners::detail::Neighbor>> serialOut(kQueries), serialIn(kQueries),
      parOut(kQueries), parIn(kQueries);
  for (std::size_t i = 0; i < kQueries; ++i) nn.nearest(queries[i], 20, 25, &serialOut[i], &serialIn[i]);
  gto::parallelFor(0, kQueries, 1, [&](std::size_t i) { nn.nearest(queries[i], 20, 25, &parOut[i], &parIn[i]); });
  for (std::size_t i = 0; i < kQueries; ++i) {
    ASSERT_EQ(parOut[i].size(), 20u);
    ASSERT_EQ(parIn[i].size(), 25u);
    for (std::size_t j = 0; j < 20; ++j) EXPECT_EQ(parOut[i][j].id, serialOut[i][j].id) << i << " out " << j;
    for (std::size_t j = 0; j < 25; ++j) EXPECT_EQ(parIn[i][j].id, serialIn[i][j].id) << i << " in " << j;
  }
  // parallelFor passes the first exception on, after all threads finished.
  EXPECT_THROW(gto::parallelFor(0, 100, 1, [](std::size_t i) {
                 if (i == 37) throw std::runtime_error("item 37");
               }),
               std::runtime_error);
}

TEST(BatchPlanners, ParametersRoundTripThroughParams) {
  gto::test::ScopedOmplLogLevel quiet(ompl::msg::LOG_WARN);  // ParamSet logs every value set
  Problem p;
  gto::planners::BatchPRMstar prm(p.si, p.steer);
  std::vector<std::string> names;
  prm.params().getParamNames(names);
  EXPECT_EQ(names, (std::vector<std::string>{"growth_factor", "heuristic_factor", "informed", "initial_samples",
                                             "k_factor", "max_round_samples", "path_bias", "path_step"}));
  expectRoundTrip(prm, "informed", "0");
  EXPECT_FALSE(prm.getInformed());
  expectRoundTrip(prm, "path_bias", "0.25");
  EXPECT_EQ(prm.getPathBias(), 0.25);
  expectRefused(prm, "path_bias", "1");
  expectRefused(prm, "path_bias", "-0.1");
  expectRoundTrip(prm, "initial_samples", "17");
  expectRoundTrip(prm, "growth_factor", "1.5");
  expectRoundTrip(prm, "max_round_samples", "333");
  expectRoundTrip(prm, "k_factor", "1.25");
  expectRoundTrip(prm, "heuristic_factor", "0.5");
  expectRoundTrip(prm, "path_step", "0.25");
  EXPECT_EQ(prm.getInitialSamples(), 17u);
  EXPECT_EQ(prm.getGrowthFactor(), 1.5);
  EXPECT_EQ(prm.getMaxRoundSamples(), 333u);
  EXPECT_EQ(prm.getKFactor(), 1.25);
  EXPECT_EQ(prm.getHeuristicFactor(), 0.5);
  EXPECT_EQ(prm.getPathStep(), 0.25);
  expectRefused(prm, "initial_samples", "0");
  expectRefused(prm, "growth_factor", "0.5");
  expectRefused(prm, "max_round_samples", "0");
  expectRefused(prm, "k_factor", "0");
  expectRefused(prm, "heuristic_factor", "1");
  expectRefused(prm, "path_step", "-1");
  // Called directly, a setter says what is wrong (NaN cannot go through setParam: OMPL's own
  // string conversion rejects it with an exception of its own).
  EXPECT_THROW(prm.setPathStep(std::nan("")), std::invalid_argument);
  EXPECT_THROW(prm.setGrowthFactor(std::numeric_limits<double>::infinity()), std::invalid_argument);
  try {
    prm.setHeuristicFactor(1.0);
    ADD_FAILURE() << "setHeuristicFactor(1.0) did not throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "BatchPRMstar: heuristic_factor must be in [0, 1) (got 1)");
  }

  gto::planners::BatchRRTstar rrt(p.si, p.steer);
  names.clear();
  rrt.params().getParamNames(names);
  EXPECT_EQ(names, (std::vector<std::string>{"batch_size", "goal_bias", "heuristic_factor", "k_factor", "path_step",
                                             "range"}));
  expectRoundTrip(rrt, "batch_size", "48");
  expectRoundTrip(rrt, "range", "7.5");
  expectRoundTrip(rrt, "goal_bias", "0.2");
  expectRoundTrip(rrt, "k_factor", "2");
  expectRoundTrip(rrt, "heuristic_factor", "0.9");
  expectRoundTrip(rrt, "path_step", "0.5");
  EXPECT_EQ(rrt.getBatchSize(), 48u);
  EXPECT_EQ(rrt.getRange(), 7.5);
  EXPECT_EQ(rrt.getGoalBias(), 0.2);
  expectRefused(rrt, "batch_size", "0");
  expectRefused(rrt, "range", "-2");
  expectRefused(rrt, "goal_bias", "1.5");
  expectRefused(rrt, "k_factor", "-1");
  expectRefused(rrt, "heuristic_factor", "-0.1");
  expectRefused(rrt, "path_step", "0");
  EXPECT_THROW(rrt.setRange(std::nan("")), std::invalid_argument);
}

TEST(BatchPlanners, RejectBadSpacesAndSteering) {
  Problem p;
  // A plain SE(2) space (no Dubins lower bound), another turning radius, no BatchSteer.
  auto se2 = std::make_shared<ob::SE2StateSpace>();
  ob::RealVectorBounds b(2);
  b.setLow(0);
  b.setHigh(40);
  se2->setBounds(b);
  auto plainSi = std::make_shared<ob::SpaceInformation>(se2);
  EXPECT_THROW(gto::planners::BatchPRMstar(plainSi, p.steer), ompl::Exception);
  EXPECT_THROW(gto::planners::BatchRRTstar(plainSi, p.steer), ompl::Exception);
  auto otherCar = std::make_shared<DubinsCarSpace>(2 * kRho);
  otherCar->setBounds(b);
  auto otherSi = std::make_shared<ob::SpaceInformation>(otherCar);
  EXPECT_THROW(gto::planners::BatchPRMstar(otherSi, p.steer), ompl::Exception);
  EXPECT_THROW(gto::planners::BatchRRTstar(otherSi, p.steer), ompl::Exception);
  EXPECT_THROW(gto::planners::BatchPRMstar(p.si, nullptr), ompl::Exception);
  EXPECT_THROW(gto::planners::BatchRRTstar(p.si, nullptr), ompl::Exception);
  try {
    gto::planners::BatchPRMstar planner(plainSi, p.steer);
    ADD_FAILURE() << "a plain SE2 space was accepted";
  } catch (const ompl::Exception& e) {
    EXPECT_NE(std::string(e.what()).find("DubinsCarSpace"), std::string::npos) << e.what();
  }
}

/// solve() of both planners on pdef returns `expected` at once (well within 1 s).
void expectStatus(Problem& p, const ob::ProblemDefinitionPtr& pdef, ob::PlannerStatus::StatusType expected) {
  gto::test::ScopedOmplLogLevel quiet(ompl::msg::LOG_NONE);  // each says why with OMPL_ERROR
  gto::planners::BatchPRMstar prm(p.si, p.steer);
  gto::planners::BatchRRTstar rrt(p.si, p.steer);
  for (ob::Planner* planner : {static_cast<ob::Planner*>(&prm), static_cast<ob::Planner*>(&rrt)}) {
    if (pdef) planner->setProblemDefinition(pdef);
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(planner->solve(10.0), expected) << planner->getName();
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0) << planner->getName();
  }
}

TEST(BatchPlanners, BadProblemsGiveAStatusNotACrash) {
  Problem p;
  ob::ScopedState<> good(p.si), inTree(p.si), outside(p.si);
  p.space->setPose(good.get(), kStart);
  const gto::env::Tree& t = p.forest.trees().front();
  p.space->setPose(inTree.get(), {t.x, t.y, 0.0});
  p.space->setPose(outside.get(), {-5, 20, 0.0});

  expectStatus(p, nullptr, ob::PlannerStatus::ABORT);  // no problem definition

  auto noStart = std::make_shared<ob::ProblemDefinition>(p.si);
  noStart->setGoalState(good);
  expectStatus(p, noStart, ob::PlannerStatus::INVALID_START);

  auto badStart = std::make_shared<ob::ProblemDefinition>(p.si);
  badStart->setStartAndGoalStates(inTree, good);
  expectStatus(p, badStart, ob::PlannerStatus::INVALID_START);

  auto noGoal = std::make_shared<ob::ProblemDefinition>(p.si);
  noGoal->addStartState(good);
  expectStatus(p, noGoal, ob::PlannerStatus::INVALID_GOAL);

  auto goalInTree = std::make_shared<ob::ProblemDefinition>(p.si);
  goalInTree->setStartAndGoalStates(good, inTree);
  expectStatus(p, goalInTree, ob::PlannerStatus::INVALID_GOAL);

  auto goalOutside = std::make_shared<ob::ProblemDefinition>(p.si);
  goalOutside->setStartAndGoalStates(good, outside);
  expectStatus(p, goalOutside, ob::PlannerStatus::INVALID_GOAL);

  auto goalStates = std::make_shared<ob::ProblemDefinition>(p.si);
  goalStates->addStartState(good);
  auto gs = std::make_shared<ob::GoalStates>(p.si);
  gs->addState(good);
  goalStates->setGoal(gs);
  expectStatus(p, goalStates, ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE);
}

TEST(BatchPlanners, AStartAtTheGoalIsAZeroCostSolution) {
  gto::test::ScopedOmplLogLevel quiet(ompl::msg::LOG_WARN);
  Problem p;
  ob::ScopedState<> s(p.si);
  p.space->setPose(s.get(), kGoal);
  auto pdef = std::make_shared<ob::ProblemDefinition>(p.si);
  pdef->setStartAndGoalStates(s, s);
  gto::planners::BatchPRMstar prm(p.si, p.steer);
  gto::planners::BatchRRTstar rrt(p.si, p.steer);
  for (ob::Planner* planner : {static_cast<ob::Planner*>(&prm), static_cast<ob::Planner*>(&rrt)}) {
    pdef->clearSolutionPaths();
    planner->setProblemDefinition(pdef);
    EXPECT_EQ(planner->solve(10.0), ob::PlannerStatus::EXACT_SOLUTION) << planner->getName();
    EXPECT_EQ(pdef->getSolutions().front().cost_.value(), 0.0);
    EXPECT_EQ(pdef->getSolutionPath()->as<og::PathGeometric>()->getStateCount(), 1u);
  }
  EXPECT_EQ(p.steer->stats().calls, 0u);  // nothing to steer
}

TEST(BatchPlanners, RunInOmplBenchmark) {
  gto::test::ScopedOmplLogLevel quiet(ompl::msg::LOG_ERROR);
  gto::test::reseedOmpl(kSeed);
  Problem p;
  og::SimpleSetup ss(p.si);
  ob::ScopedState<> start(p.si), goal(p.si);
  p.space->setPose(start.get(), kStart);
  p.space->setPose(goal.get(), kGoal);
  ss.setStartAndGoalStates(start, goal);
  ompl::tools::Benchmark bench(ss, "gputrajopt planners");
  auto prm = std::make_shared<gto::planners::BatchPRMstar>(p.si, p.steer);
  prm->setInitialSamples(20);
  auto rrt = std::make_shared<gto::planners::BatchRRTstar>(p.si, p.steer);
  rrt->setBatchSize(16);
  bench.addPlanner(prm);
  bench.addPlanner(rrt);
  // Cached edges would make the second planner's run cheaper: clear them before each run.
  bench.setPreRunEvent([&p](const ob::PlannerPtr&) { p.steer->clearCache(); });
  // No simplification: OMPL's simplifier would replace optimized motions by analytic ones.
  ompl::tools::Benchmark::Request req(0.5, 4096.0, 1, 0.05, false, false, false);
  bench.benchmark(req);
  const auto& exp = bench.getRecordedExperimentData();
  ASSERT_EQ(exp.planners.size(), 2u);

  for (const auto& pe : exp.planners) {
    ASSERT_EQ(pe.runs.size(), 1u) << pe.name;
    // EXACT_SOLUTION or TIMEOUT: a slow (sanitized) build may not reach a solution in time.
    const std::string status = pe.runs[0].at("status ENUM");
    EXPECT_TRUE(status == std::to_string(ob::PlannerStatus::EXACT_SOLUTION) ||
                status == std::to_string(ob::PlannerStatus::TIMEOUT))
        << pe.name << ": " << status;
    // OMPL's own columns describe the path right (OptimizedPath): PathGeometric's would add
    // 2 pi rho loops between dense states of a spline that turns ~0.2% tighter than rho.
    if (pe.runs[0].at("solved BOOLEAN") == "1") {
      EXPECT_EQ(pe.runs[0].at("correct solution BOOLEAN"), "1") << pe.name;
      // The log writes the length with 6 significant digits.
      EXPECT_NEAR(std::stod(pe.runs[0].at("solution length REAL")), std::stod(pe.runs[0].at("best cost REAL")),
                  1e-5 * std::stod(pe.runs[0].at("best cost REAL")))
          << pe.name;
    }
    EXPECT_EQ(pe.common.count("path_step"), 1u) << pe.name;  // the declared parameters
    EXPECT_NE(std::find(pe.progressPropertyNames.begin(), pe.progressPropertyNames.end(), "best cost REAL"),
              pe.progressPropertyNames.end())
        << pe.name;
    ASSERT_EQ(pe.runsProgressData.size(), 1u) << pe.name;
  }
  // PRM's first round, once started, runs to its end, and finds a path on this problem.
  EXPECT_EQ(exp.planners[0].runs[0].at("solved BOOLEAN"), "1");
  EXPECT_EQ(exp.planners[0].name, "geometric_BatchPRMstar");
  EXPECT_EQ(exp.planners[1].name, "geometric_BatchRRTstar");
}

}  // namespace

namespace {

/// Means of statistics of informed samples that a non-uniform sampler would shift: position,
/// heading (cos, sin), the Euclidean sum of distances to the first start and the goal (radial
/// bias inside an ellipse), and the share of samples inside every start's ellipse (overlap
/// weighting with several starts).
struct SampleStats {
  std::array<double, 6> mean{}, var{};
};

SampleStats sampleStats(const std::vector<Pose>& samples, const std::vector<Pose>& starts, const Pose& goal, double sum) {
  SampleStats st;
  const double n = static_cast<double>(samples.size());
  for (const Pose& p : samples) {
    const auto d = [&](const Pose& a) { return std::hypot(p[0] - a[0], p[1] - a[1]); };
    bool inAll = true;
    for (const Pose& s : starts) inAll = inAll && d(s) + d(goal) < sum;
    const std::array<double, 6> v{p[0], p[1], std::cos(p[2]), std::sin(p[2]), d(starts[0]) + d(goal), inAll ? 1.0 : 0.0};
    for (int i = 0; i < 6; ++i) {
      st.mean[i] += v[i] / n;
      st.var[i] += v[i] * v[i] / n;
    }
  }
  for (int i = 0; i < 6; ++i) st.var[i] -= st.mean[i] * st.mean[i];
  return st;
}

/// The informed sampler against brute-force rejection from the whole space (seeded): every
/// sample in the set and valid, and the same distribution (means within 5 standard errors).
void expectInformedUniform(const std::vector<Pose>& starts, double costFactor) {
  Problem p;
  const double factor = 0.99;
  gto::planners::detail::InformedSampler sampler(p.si, kRho, starts, kGoal, factor);
  const double c = costFactor * sampler.bound(starts[0]) / factor;  // bound(start) = factor * D(start, goal)
  // The ellipses must be smaller than the space, or the sampler draws from the whole space.
  double area = 0;
  for (const Pose& s : starts) {
    const double a = c / factor / 2, d = std::hypot(kGoal[0] - s[0], kGoal[1] - s[1]) / 2;
    area += M_PI * a * std::sqrt(a * a - d * d);
  }
  ASSERT_LT(area, 40.0 * 40.0);
  const auto lb = [&](const Pose& q) {
    double from = std::numeric_limits<double>::infinity();
    for (const Pose& s : starts) from = std::min(from, gto::steer::analyticDubinsPath(s, q, kRho).length());
    return factor * (from + gto::steer::analyticDubinsPath(q, kGoal, kRho).length());
  };
  constexpr std::size_t kSamples = 6000;
  std::vector<Pose> informed, brute;
  ob::ScopedState<> st(p.si);
  while (informed.size() < kSamples) {
    ASSERT_TRUE(sampler.sample(st.get(), c, 100000));
    const Pose q = DubinsCarSpace::pose(st.get());
    ASSERT_LT(lb(q), c);
    ASSERT_TRUE(p.valid(q));
    ASSERT_TRUE(p.si->satisfiesBounds(st.get()));
    informed.push_back(q);
  }
  std::mt19937_64 rng(20261215);
  std::uniform_real_distribution<double> ux(0, 40), uth(-M_PI, M_PI);
  while (brute.size() < kSamples) {
    const Pose q{ux(rng), ux(rng), uth(rng)};
    if (lb(q) < c && p.valid(q)) brute.push_back(q);
  }
  const SampleStats a = sampleStats(informed, starts, kGoal, c / factor),
                    b = sampleStats(brute, starts, kGoal, c / factor);
  const char* names[6] = {"x", "y", "cos theta", "sin theta", "focal sum", "in every ellipse"};
  for (int i = 0; i < 6; ++i) {
    const double se = std::sqrt((a.var[i] + b.var[i]) / static_cast<double>(kSamples));
    EXPECT_LT(std::abs(a.mean[i] - b.mean[i]), 5 * se + 1e-12) << names[i] << ": " << a.mean[i] << " vs " << b.mean[i];
  }
  EXPECT_GE(sampler.draws(), sampler.accepted());
  EXPECT_EQ(sampler.accepted(), kSamples);
}

}  // namespace

TEST(InformedSampler, UniformOverTheInformedSetOfOneStart) { expectInformedUniform({kStart}, 1.05); }

TEST(InformedSampler, UniformOverTheUnionOfSeveralStarts) {
  // Two starts a few metres apart: their ellipses overlap over most of their area.
  expectInformedUniform({kStart, Pose{kStart[0] + 4, kStart[1] - 3, kStart[2] + 0.5}}, 1.08);
}

TEST(InformedSampler, LargeCostSamplesTheWholeSpaceAndTinyCostNothing) {
  Problem p;
  gto::planners::detail::InformedSampler sampler(p.si, kRho, {kStart}, kGoal, 0.99);
  ob::ScopedState<> st(p.si);
  // Infinite cost: the whole space (every valid state qualifies).
  for (int i = 0; i < 200; ++i) {
    ASSERT_TRUE(sampler.sample(st.get(), std::numeric_limits<double>::infinity(), 10000));
    EXPECT_TRUE(p.valid(DubinsCarSpace::pose(st.get())));
  }
  // Below the start's own bound: the set is empty, and sample() gives up after its tries.
  EXPECT_FALSE(sampler.sample(st.get(), 0.5 * sampler.bound(kStart), 1000));
  EXPECT_THROW(gto::planners::detail::InformedSampler(p.si, kRho, {}, kGoal, 0.99), std::invalid_argument);
  EXPECT_THROW(gto::planners::detail::InformedSampler(p.si, kRho, {kStart}, kGoal, 0.0), std::invalid_argument);
}
