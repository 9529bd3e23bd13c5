// BatchRRTstar: a batch of extensions per round, one steer() call for parents and goal
// connections, one for rewiring.
#include "planners/batch_rrtstar.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <string>
#include <utility>

#include <ompl/base/PlannerData.h>
#include <ompl/tools/config/SelfConfig.h>
#include <ompl/util/Console.h>

namespace gto::planners {

namespace ob = ompl::base;

namespace {

bool positiveFinite(double v) { return v > 0 && std::isfinite(v); }

}  // namespace

BatchRRTstar::BatchRRTstar(const ob::SpaceInformationPtr& si, std::shared_ptr<steer::BatchSteer> steer)
    : ob::Planner(si, "BatchRRTstar"),
      steer_(std::move(steer)),
      space_(&detail::checkSpaceAndSteer("BatchRRTstar", si, steer_.get())),
      neighbors_(space_->rho()) {
  pathStep_ = space_->rho() / 10.0;
  specs_.recognizedGoal = ob::GOAL_STATE;
  specs_.approximateSolutions = false;
  specs_.optimizingPaths = true;
  specs_.directed = true;
  specs_.multithreaded = false;
  specs_.canReportIntermediateSolutions = true;

  declareParam<unsigned>("batch_size", this, &BatchRRTstar::setBatchSize, &BatchRRTstar::getBatchSize, "1:1:100000");
  declareParam<double>("range", this, &BatchRRTstar::setRange, &BatchRRTstar::getRange, "0.:1.:10000.");
  declareParam<double>("goal_bias", this, &BatchRRTstar::setGoalBias, &BatchRRTstar::getGoalBias, "0.:.05:1.");
  declareParam<double>("k_factor", this, &BatchRRTstar::setKFactor, &BatchRRTstar::getKFactor, "0.1:0.1:4.");
  declareParam<double>("heuristic_factor", this, &BatchRRTstar::setHeuristicFactor,
                       &BatchRRTstar::getHeuristicFactor, "0.:0.01:0.99");
  declareParam<double>("path_step", this, &BatchRRTstar::setPathStep, &BatchRRTstar::getPathStep, "0.001:0.01:10.");

  // Polled by ompl::tools::Benchmark from another thread: atomics only.
  addPlannerProgressProperty("iterations INTEGER", [this] { return std::to_string(roundCount_.load()); });
  addPlannerProgressProperty("best cost REAL", [this] { return std::to_string(bestCost_.load()); });
  addPlannerProgressProperty("edges solved INTEGER", [this] { return std::to_string(edgesSolved_.load()); });
  addPlannerProgressProperty("vertices INTEGER", [this] { return std::to_string(nodeCount_.load()); });
}

BatchRRTstar::~BatchRRTstar() {
  freeTree();
  if (goal_ != nullptr) si_->freeState(goal_);
}

// ---- Parameters: a bad value throws std::invalid_argument (see BatchPRMstar) ---------------------

void BatchRRTstar::setBatchSize(unsigned n) {
  if (n < 1) detail::refuseParameter(getName(), "batch_size", ">= 1", n);
  batchSize_ = n;
}

void BatchRRTstar::setRange(double metres) {
  if (!(metres >= 0) || !std::isfinite(metres)) detail::refuseParameter(getName(), "range", ">= 0 and finite [m]", metres);
  range_ = metres;
}

void BatchRRTstar::setGoalBias(double p) {
  if (!(p >= 0 && p <= 1)) detail::refuseParameter(getName(), "goal_bias", "in [0, 1]", p);
  goalBias_ = p;
}

void BatchRRTstar::setKFactor(double f) {
  if (!positiveFinite(f)) detail::refuseParameter(getName(), "k_factor", "positive and finite", f);
  kFactor_ = f;
}

void BatchRRTstar::setHeuristicFactor(double f) {
  if (!(f >= 0.0 && f < 1.0)) detail::refuseParameter(getName(), "heuristic_factor", "in [0, 1)", f);
  heuristicFactor_ = f;
}

void BatchRRTstar::setPathStep(double metres) {
  if (!positiveFinite(metres)) detail::refuseParameter(getName(), "path_step", "positive and finite [m]", metres);
  pathStep_ = metres;
}

// ---- Planner interface --------------------------------------------------------------------------

void BatchRRTstar::setup() {
  ob::Planner::setup();
  configureRange();
  if (!sampler_) sampler_ = si_->allocStateSampler();
}

void BatchRRTstar::configureRange() {
  // OMPL's rule for RRT-like planners: 0.2 times the space's maximum extent when unset.
  ompl::tools::SelfConfig sc(si_, getName());
  sc.configurePlannerRange(range_);
}

void BatchRRTstar::freeTree() {
  for (Node& n : nodes_) si_->freeState(n.state);
  nodes_.clear();
  rootCount_ = 0;
  goalLinks_.clear();
  goalTried_.clear();
  neighbors_.clear();
  bestCost_ = std::numeric_limits<double>::infinity();
  bestEdges_.clear();
  nodeCount_ = 0;
}

void BatchRRTstar::clear() {
  ob::Planner::clear();
  freeTree();
  if (goal_ != nullptr) si_->freeState(goal_);
  goal_ = nullptr;
  rounds_.clear();
  roundCount_ = 0;
  edgesSolved_ = 0;
}

std::size_t BatchRRTstar::addNode(ob::State* state, std::size_t parent, double edgeCost,
                                  std::shared_ptr<const Trajectory> trajectory) {
  Node n;
  n.state = state;
  n.parent = parent;
  n.edgeCost = edgeCost;
  n.cost = parent == kNone ? 0.0 : nodes_[parent].cost + edgeCost;
  n.trajectory = std::move(trajectory);
  nodes_.push_back(std::move(n));
  const std::size_t id = nodes_.size() - 1;
  if (parent != kNone) nodes_[parent].children.push_back(id);
  neighbors_.add(steer::DubinsCarSpace::pose(state));
  goalTried_.push_back(0);
  nodeCount_ = nodes_.size();
  return id;
}

bool BatchRRTstar::denseValid(const Trajectory& trajectory) {
  const bool ok = detail::denseStatesValid(*si_, *space_, trajectory, pathStep_ / space_->car().speed);
  if (!ok) ++denseRejected_;
  return ok;
}

ob::PlannerStatus BatchRRTstar::solve(const ob::PlannerTerminationCondition& ptc) {
  const detail::ProblemStates problem = detail::checkProblem(getName(), si_, pdef_);
  if (problem.status != ob::PlannerStatus::UNKNOWN) return problem.status;
  if (!isSetup()) setup();
  if (range_ <= 0) configureRange();  // set to 0 after setup()
  opt_ = detail::pathLengthObjective(getName(), si_, pdef_);

  // A tree grown for another goal state keeps its costs but not its goal connections; start
  // over, as for a new problem.
  if (goal_ != nullptr && !si_->equalStates(goal_, problem.goal)) {
    OMPL_INFORM("%s: the goal state changed; starting a new tree", getName().c_str());
    freeTree();
    rounds_.clear();
    pis_.restart();  // the start states again, as roots of the new tree
  }
  if (goal_ == nullptr)
    goal_ = si_->cloneState(problem.goal);
  else
    si_->copyState(goal_, problem.goal);

  while (const ob::State* s = pis_.nextStart()) {
    bool known = false;
    for (std::size_t i = 0; i < nodes_.size() && !known; ++i)
      known = nodes_[i].parent == kNone && si_->equalStates(nodes_[i].state, s);
    if (known) continue;
    addNode(si_->cloneState(s), kNone, 0.0, nullptr);
    ++rootCount_;
  }
  if (rootCount_ == 0) {
    OMPL_ERROR("%s: there are no valid start states", getName().c_str());
    return ob::PlannerStatus::INVALID_START;
  }
  for (const Node& n : nodes_) {
    if (n.parent == kNone && bestCost_.load() > 0 && pdef_->getGoal()->isSatisfied(n.state)) {
      bestCost_ = 0.0;
      bestEdges_.clear();  // the start is the goal: a path of no edges
      const std::vector<const ob::State*> vertices{n.state};
      detail::reportSolution(this, pdef_, opt_, detail::solutionPath(si_, vertices, {}, pathStep_ / space_->car().speed),
                             vertices, 0.0);
    }
  }

  OMPL_INFORM("%s: starting with %zu nodes (range %g m, batch size %u)", getName().c_str(), nodes_.size(), range_,
              batchSize_);
  try {
    while (!ptc && bestCost_.load() > 0 && !opt_->isSatisfied(ob::Cost(bestCost_.load()))) {
      if (!runRound(ptc)) break;
    }
  } catch (const std::exception& e) {
    OMPL_ERROR("%s: steering failed: %s", getName().c_str(), e.what());
    return std::isfinite(bestCost_.load()) ? ob::PlannerStatus::EXACT_SOLUTION : ob::PlannerStatus::CRASH;
  }
  OMPL_INFORM("%s: %zu rounds, %zu nodes, %zu goal connections, best cost %g", getName().c_str(), rounds_.size(),
              nodes_.size(), goalLinks_.size(), bestCost_.load());
  return std::isfinite(bestCost_.load()) ? ob::PlannerStatus::EXACT_SOLUTION : ob::PlannerStatus::TIMEOUT;
}

bool BatchRRTstar::runRound(const ob::PlannerTerminationCondition& ptc) {
  const unsigned dim = si_->getStateDimension();
  const steer::Pose goal = steer::DubinsCarSpace::pose(goal_);
  const double rho = space_->rho();
  RrtRound round;
  denseRejected_ = 0;

  // 1. Extensions from the tree as it stands at the start of the round.
  struct Tentative {
    ob::State* state = nullptr;
    steer::Pose pose{};
    std::size_t nearest = 0;  ///< the node it extends from
    std::vector<std::size_t> parents;
    std::size_t firstPair = 0;  ///< its parent edges are pairs[firstPair ...]
    std::size_t goalPair = kNone;
  };
  std::vector<Tentative> tentative;
  std::vector<std::size_t> goalAttempts;  // nodes whose goal edge is asked for directly
  const std::size_t kIn = detail::kNearestCount(kFactor_, dim, nodes_.size() + 1);
  std::vector<detail::Neighbor> near;
  ob::State* sample = si_->allocState();
  for (unsigned i = 0; i < batchSize_; ++i) {
    if (ptc) {
      si_->freeState(sample);
      for (Tentative& t : tentative) si_->freeState(t.state);
      return false;
    }
    if (rng_.uniform01() < goalBias_)
      si_->copyState(sample, goal_);
    else
      sampler_->sampleUniform(sample);
    neighbors_.nearest(steer::DubinsCarSpace::pose(sample), 0, 1, nullptr, &near);
    if (near.empty()) continue;  // the sample is a tree node
    const std::size_t from = near.front().id;
    const double d = near.front().bound;
    ob::State* x = si_->allocState();
    if (d > range_)
      space_->interpolate(nodes_[from].state, sample, range_ / d, x);
    else
      si_->copyState(x, sample);
    const steer::Pose px = steer::DubinsCarSpace::pose(x);
    if (steer::sameDubinsPose(px, goal, rho)) {
      // The goal within reach: ask for the edge to it instead of making it a node.
      if (!goalTried_[from]) {
        goalTried_[from] = 1;
        goalAttempts.push_back(from);
      }
      si_->freeState(x);
      continue;
    }
    if (!si_->satisfiesBounds(x) || !si_->isValid(x)) {
      si_->freeState(x);
      continue;
    }
    Tentative t;
    t.state = x;
    t.pose = px;
    t.nearest = from;  // the parent candidates are searched below
    tentative.push_back(std::move(t));
  }
  si_->freeState(sample);
  round.tentative = tentative.size();
  // Parent candidates: the kIn nearest nodes into each extension, searched on all cores (the
  // tree is not changed until the batch returns), then the nearest node if not among them.
  parallelFor(0, tentative.size(), detail::kMinSearchesPerThread, [&](std::size_t i) {
    Tentative& t = tentative[i];
    std::vector<detail::Neighbor> in;
    neighbors_.nearest(t.pose, 0, kIn, nullptr, &in);
    for (const detail::Neighbor& n : in) t.parents.push_back(n.id);
    if (std::find(t.parents.begin(), t.parents.end(), t.nearest) == t.parents.end()) t.parents.push_back(t.nearest);
  });

  // 2. One batch: parent candidates and goal connections.
  std::vector<steer::PosePair> pairs;
  for (Tentative& t : tentative) {
    t.firstPair = pairs.size();
    for (std::size_t u : t.parents) pairs.push_back({neighbors_.pose(u), t.pose});
    if (neighbors_.bound(t.pose, goal) <= range_) {
      t.goalPair = pairs.size();
      pairs.push_back({t.pose, goal});
    }
  }
  const std::size_t firstGoalAttempt = pairs.size();
  for (std::size_t u : goalAttempts) pairs.push_back({neighbors_.pose(u), goal});
  round.parentEdges = pairs.size();
  std::vector<steer::SteerEdge> results;
  try {
    results = steer_->steer(pairs);
  } catch (...) {
    for (Tentative& t : tentative) si_->freeState(t.state);  // not in the tree yet
    throw;
  }
  edgesSolved_ += pairs.size();

  const auto addGoalLink = [&](std::size_t node, steer::SteerEdge& e) {
    if (!e.cert.certified) return;
    auto trajectory = std::make_shared<const Trajectory>(std::move(e.result.trajectory));
    if (!denseValid(*trajectory)) return;
    goalLinks_.push_back(GoalLink{node, e.result.cost, std::move(trajectory)});
  };
  std::vector<std::size_t> added;
  for (Tentative& t : tentative) {
    // Parents by cost-to-come through them; the first whose edge is also valid densely.
    std::vector<std::pair<double, std::size_t>> order;  // (cost-to-come, index into parents)
    for (std::size_t j = 0; j < t.parents.size(); ++j) {
      const steer::SteerEdge& e = results[t.firstPair + j];
      if (e.cert.certified) order.emplace_back(nodes_[t.parents[j]].cost + e.result.cost, j);
    }
    std::sort(order.begin(), order.end());
    std::size_t chosen = kNone;
    std::shared_ptr<const Trajectory> trajectory;
    for (const auto& option : order) {
      const std::size_t j = option.second;
      trajectory = std::make_shared<const Trajectory>(results[t.firstPair + j].result.trajectory);
      if (denseValid(*trajectory)) {
        chosen = j;
        break;
      }
    }
    if (chosen == kNone) {
      si_->freeState(t.state);
      continue;
    }
    const std::size_t id =
        addNode(t.state, t.parents[chosen], results[t.firstPair + chosen].result.cost, std::move(trajectory));
    added.push_back(id);
    if (t.goalPair != kNone) {
      goalTried_[id] = 1;
      addGoalLink(id, results[t.goalPair]);
    }
  }
  for (std::size_t i = 0; i < goalAttempts.size(); ++i) addGoalLink(goalAttempts[i], results[firstGoalAttempt + i]);
  round.added = added.size();

  // 3. One batch: rewiring edges from the new nodes that could lower a cost-to-come.
  const std::size_t kOut = detail::kNearestCount(kFactor_, dim, nodes_.size());
  std::vector<std::pair<std::size_t, std::size_t>> rewirePairs;
  pairs.clear();
  std::vector<std::vector<detail::Neighbor>> nears(added.size());
  parallelFor(0, added.size(), detail::kMinSearchesPerThread, [&](std::size_t i) {
    neighbors_.nearest(neighbors_.pose(added[i]), kOut, 0, &nears[i], nullptr);
  });
  for (std::size_t i = 0; i < added.size(); ++i) {
    const std::size_t x = added[i];
    for (const detail::Neighbor& n : nears[i]) {
      const Node& u = nodes_[n.id];
      if (u.parent == kNone || n.id == nodes_[x].parent) continue;
      if (!(nodes_[x].cost + heuristicFactor_ * n.bound < u.cost)) continue;
      rewirePairs.emplace_back(x, n.id);
      pairs.push_back({neighbors_.pose(x), neighbors_.pose(n.id)});
    }
  }
  round.rewireEdges = pairs.size();
  std::vector<Rewire> rewires;
  if (!pairs.empty()) {
    results = steer_->steer(pairs);
    edgesSolved_ += pairs.size();
    for (std::size_t i = 0; i < results.size(); ++i) {
      if (!results[i].cert.certified) continue;
      Rewire r;
      r.from = rewirePairs[i].first;
      r.to = rewirePairs[i].second;
      r.cost = results[i].result.cost;
      r.trajectory = std::make_shared<const Trajectory>(std::move(results[i].result.trajectory));
      rewires.push_back(std::move(r));
    }
  }
  // Apply every improvement until none is left: a rewire can lower the cost of another
  // rewire's tail. Each change lowers a cost strictly, so this ends.
  for (bool changed = true; changed;) {
    changed = false;
    for (Rewire& r : rewires) {
      if (r.denseCheck == 2 || !(nodes_[r.from].cost + r.cost < nodes_[r.to].cost)) continue;
      if (r.denseCheck == 0) r.denseCheck = denseValid(*r.trajectory) ? 1 : 2;
      if (r.denseCheck == 2) continue;
      reparent(r.to, r.from, r.cost, r.trajectory);
      ++round.rewired;
      changed = true;
    }
  }

  updateBestSolution();
  round.nodes = nodes_.size();
  round.bestCost = bestCost_.load();
  round.denseRejected = denseRejected_;
  rounds_.push_back(round);
  roundCount_ = rounds_.size();
  OMPL_DEBUG("%s: round %zu: %zu tentative, %zu added, %zu + %zu edges, %zu rewired, best cost %g",
             getName().c_str(), rounds_.size(), round.tentative, round.added, round.parentEdges, round.rewireEdges,
             round.rewired, round.bestCost);
  return true;
}

void BatchRRTstar::reparent(std::size_t to, std::size_t from, double edgeCost,
                            std::shared_ptr<const Trajectory> trajectory) {
  Node& n = nodes_[to];
  std::vector<std::size_t>& siblings = nodes_[n.parent].children;
  siblings.erase(std::find(siblings.begin(), siblings.end(), to));
  n.parent = from;
  n.edgeCost = edgeCost;
  n.trajectory = std::move(trajectory);
  nodes_[from].children.push_back(to);
  // New costs down the subtree, parents before children.
  std::vector<std::size_t> stack{to};
  while (!stack.empty()) {
    const std::size_t v = stack.back();
    stack.pop_back();
    nodes_[v].cost = nodes_[nodes_[v].parent].cost + nodes_[v].edgeCost;
    for (std::size_t c : nodes_[v].children) stack.push_back(c);
  }
}

void BatchRRTstar::updateBestSolution() {
  const GoalLink* best = nullptr;
  double bestCost = bestCost_.load();
  for (const GoalLink& g : goalLinks_) {
    const double c = nodes_[g.node].cost + g.cost;
    if (c < bestCost) {
      bestCost = c;
      best = &g;
    }
  }
  if (best == nullptr) return;
  // Root -> ... -> node -> goal.
  std::vector<std::size_t> chain;
  for (std::size_t v = best->node; v != kNone; v = nodes_[v].parent) chain.push_back(v);
  std::reverse(chain.begin(), chain.end());
  std::vector<const ob::State*> vertices;
  std::vector<const Trajectory*> edges;
  std::vector<std::shared_ptr<const Trajectory>> kept;
  for (std::size_t i = 0; i < chain.size(); ++i) {
    vertices.push_back(nodes_[chain[i]].state);
    if (i > 0) {
      edges.push_back(nodes_[chain[i]].trajectory.get());
      kept.push_back(nodes_[chain[i]].trajectory);
    }
  }
  vertices.push_back(goal_);
  edges.push_back(best->trajectory.get());
  kept.push_back(best->trajectory);
  bestEdges_.set(std::move(kept));
  bestCost_ = bestCost;
  detail::reportSolution(this, pdef_, opt_, detail::solutionPath(si_, vertices, edges, pathStep_ / space_->car().speed),
                         vertices, bestCost);
}

void BatchRRTstar::getPlannerData(ob::PlannerData& data) const {
  ob::Planner::getPlannerData(data);
  for (const Node& n : nodes_)
    if (n.parent == kNone) data.addStartVertex(ob::PlannerDataVertex(n.state));
  if (goal_ != nullptr) data.addGoalVertex(ob::PlannerDataVertex(goal_));
  for (const Node& n : nodes_) {
    data.addVertex(ob::PlannerDataVertex(n.state));
    if (n.parent != kNone)
      data.addEdge(ob::PlannerDataVertex(nodes_[n.parent].state), ob::PlannerDataVertex(n.state), ob::PlannerDataEdge(),
                   ob::Cost(n.edgeCost));
  }
  for (const GoalLink& g : goalLinks_)
    data.addEdge(ob::PlannerDataVertex(nodes_[g.node].state), ob::PlannerDataVertex(goal_), ob::PlannerDataEdge(),
                 ob::Cost(g.cost));
  data.properties["rounds INTEGER"] = std::to_string(rounds_.size());
  data.properties["edges solved INTEGER"] = std::to_string(edgesSolved_.load());
}

}  // namespace gto::planners
