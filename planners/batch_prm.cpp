// BatchPRMstar: rounds of samples, one BatchSteer call per round, A* over the directed roadmap.
#include "planners/batch_prm.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <queue>
#include <string>
#include <unordered_set>
#include <utility>

#include <ompl/base/PlannerData.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/util/Console.h>

namespace gto::planners {

namespace ob = ompl::base;

namespace {

using Clock = std::chrono::steady_clock;

bool positiveFinite(double v) { return v > 0 && std::isfinite(v); }

}  // namespace

BatchPRMstar::BatchPRMstar(const ob::SpaceInformationPtr& si, std::shared_ptr<steer::BatchSteer> steer)
    : ob::Planner(si, "BatchPRMstar"),
      steer_(std::move(steer)),
      space_(&detail::checkSpaceAndSteer("BatchPRMstar", si, steer_.get())),
      neighbors_(space_->rho()) {
  pathStep_ = space_->rho() / 10.0;
  specs_.recognizedGoal = ob::GOAL_STATE;
  specs_.approximateSolutions = false;
  specs_.optimizingPaths = true;
  specs_.directed = true;
  specs_.multithreaded = false;
  specs_.canReportIntermediateSolutions = true;

  declareParam<unsigned>("initial_samples", this, &BatchPRMstar::setInitialSamples, &BatchPRMstar::getInitialSamples,
                         "1:1:100000");
  declareParam<double>("growth_factor", this, &BatchPRMstar::setGrowthFactor, &BatchPRMstar::getGrowthFactor,
                       "1.:0.5:8.");
  declareParam<unsigned>("max_round_samples", this, &BatchPRMstar::setMaxRoundSamples,
                         &BatchPRMstar::getMaxRoundSamples, "1:1:1000000");
  declareParam<double>("k_factor", this, &BatchPRMstar::setKFactor, &BatchPRMstar::getKFactor, "0.1:0.1:4.");
  declareParam<double>("heuristic_factor", this, &BatchPRMstar::setHeuristicFactor,
                       &BatchPRMstar::getHeuristicFactor, "0.:0.01:0.99");
  declareParam<bool>("informed", this, &BatchPRMstar::setInformed, &BatchPRMstar::getInformed, "0,1");
  declareParam<double>("path_bias", this, &BatchPRMstar::setPathBias, &BatchPRMstar::getPathBias, "0.:0.05:0.95");
  declareParam<double>("path_step", this, &BatchPRMstar::setPathStep, &BatchPRMstar::getPathStep, "0.001:0.01:10.");

  // Polled by ompl::tools::Benchmark from another thread: atomics only.
  addPlannerProgressProperty("iterations INTEGER", [this] { return std::to_string(roundCount_.load()); });
  addPlannerProgressProperty("best cost REAL", [this] { return std::to_string(bestCost_.load()); });
  addPlannerProgressProperty("edges solved INTEGER", [this] { return std::to_string(edgesSolved_.load()); });
  addPlannerProgressProperty("vertices INTEGER", [this] { return std::to_string(vertexCount_.load()); });
}

BatchPRMstar::~BatchPRMstar() { freeRoadmap(); }

// ---- Parameters: a bad value throws std::invalid_argument, which OMPL's ParamSet turns into
// setParam() returning false with a warning (so Benchmark configurations cannot crash on it).

void BatchPRMstar::setInitialSamples(unsigned n) {
  if (n < 1) detail::refuseParameter(getName(), "initial_samples", ">= 1", n);
  initialSamples_ = n;
}

void BatchPRMstar::setGrowthFactor(double f) {
  if (!(f >= 1.0) || !std::isfinite(f)) detail::refuseParameter(getName(), "growth_factor", ">= 1 and finite", f);
  growthFactor_ = f;
}

void BatchPRMstar::setMaxRoundSamples(unsigned n) {
  if (n < 1) detail::refuseParameter(getName(), "max_round_samples", ">= 1", n);
  maxRoundSamples_ = n;
}

void BatchPRMstar::setKFactor(double f) {
  if (!positiveFinite(f)) detail::refuseParameter(getName(), "k_factor", "positive and finite", f);
  kFactor_ = f;
}

void BatchPRMstar::setHeuristicFactor(double f) {
  if (!(f >= 0.0 && f < 1.0)) detail::refuseParameter(getName(), "heuristic_factor", "in [0, 1)", f);
  heuristicFactor_ = f;
}

void BatchPRMstar::setPathBias(double share) {
  if (!(share >= 0.0 && share < 1.0)) detail::refuseParameter(getName(), "path_bias", "in [0, 1)", share);
  pathBias_ = share;
}

void BatchPRMstar::setPathStep(double metres) {
  if (!positiveFinite(metres)) detail::refuseParameter(getName(), "path_step", "positive and finite [m]", metres);
  pathStep_ = metres;
}

// ---- Planner interface --------------------------------------------------------------------------

void BatchPRMstar::setup() {
  ob::Planner::setup();
  if (!sampler_) sampler_ = si_->allocValidStateSampler();
}

void BatchPRMstar::freeRoadmap() {
  for (ob::State* s : states_) si_->freeState(s);
  states_.clear();
  out_.clear();
  startIds_.clear();
  pendingIds_.clear();
  haveGoal_ = false;
  neighbors_.clear();
  informedSampler_.reset();
  pathPoses_.clear();
  lbFrom_.clear();
  lbTo_.clear();
  edgeCount_ = 0;
  bestCost_ = std::numeric_limits<double>::infinity();
  bestEdges_.clear();
  vertexCount_ = 0;
}

void BatchPRMstar::clear() {
  ob::Planner::clear();
  freeRoadmap();
  rounds_.clear();
  roundCount_ = 0;
  edgesSolved_ = 0;
}

std::size_t BatchPRMstar::addVertex(const ob::State* state) {
  states_.push_back(si_->cloneState(state));
  out_.emplace_back();
  const std::size_t id = neighbors_.add(steer::DubinsCarSpace::pose(state));
  vertexCount_ = states_.size();
  return id;
}

ob::PlannerStatus BatchPRMstar::solve(const ob::PlannerTerminationCondition& ptc) {
  const detail::ProblemStates problem = detail::checkProblem(getName(), si_, pdef_);
  if (problem.status != ob::PlannerStatus::UNKNOWN) return problem.status;
  if (!isSetup()) setup();
  opt_ = detail::pathLengthObjective(getName(), si_, pdef_);

  // A roadmap grown for another goal state is of no use for this one's connections.
  if (haveGoal_ && !si_->equalStates(states_[goalId_], problem.goal)) {
    OMPL_INFORM("%s: the goal state changed; starting a new roadmap", getName().c_str());
    freeRoadmap();
    rounds_.clear();  // round sizes start again from initial_samples
    pis_.restart();   // the start states again, for the new roadmap
  }
  while (const ob::State* s = pis_.nextStart()) {
    const bool known = std::any_of(startIds_.begin(), startIds_.end(),
                                   [&](std::size_t id) { return si_->equalStates(states_[id], s); });
    if (known) continue;
    const std::size_t id = addVertex(s);
    startIds_.push_back(id);
    pendingIds_.push_back(id);
  }
  if (startIds_.empty()) {
    OMPL_ERROR("%s: there are no valid start states", getName().c_str());
    return ob::PlannerStatus::INVALID_START;
  }
  if (!haveGoal_) {
    goalId_ = addVertex(problem.goal);
    haveGoal_ = true;
    pendingIds_.push_back(goalId_);
  }

  // A start that already satisfies the goal needs no motion at all.
  for (std::size_t id : startIds_) {
    if (bestCost_.load() > 0 && pdef_->getGoal()->isSatisfied(states_[id])) {
      bestCost_ = 0.0;
      bestEdges_.clear();  // the start is the goal: a path of no edges
      const std::vector<const ob::State*> vertices{states_[id]};
      detail::reportSolution(this, pdef_, opt_, detail::solutionPath(si_, vertices, {}, pathStep_ / space_->car().speed),
                             vertices, 0.0);
    }
  }

  // The informed set depends on the starts, the goal and the heuristic factor: rebuilt when
  // they change, and the bounds of every vertex with it.
  if (informed_ && heuristicFactor_ > 0 &&
      (!informedSampler_ || informedStarts_ != startIds_.size() || informedFactor_ != heuristicFactor_)) {
    std::vector<steer::Pose> starts;
    for (std::size_t id : startIds_) starts.push_back(neighbors_.pose(id));
    informedSampler_ = std::make_unique<detail::InformedSampler>(si_, space_->rho(), std::move(starts),
                                                                 neighbors_.pose(goalId_), heuristicFactor_);
    informedStarts_ = startIds_.size();
    informedFactor_ = heuristicFactor_;
    lbFrom_.clear();
    lbTo_.clear();
  }
  OMPL_INFORM("%s: starting with %zu vertices and %zu edges", getName().c_str(), states_.size(), edgeCount_);
  try {
    // Cost 0 (a start in the goal) cannot improve; the objective may be satisfied earlier.
    while (!ptc && bestCost_.load() > 0 && !opt_->isSatisfied(ob::Cost(bestCost_.load()))) {
      if (!runRound(ptc)) break;
    }
  } catch (const std::exception& e) {
    // A batch-wide steering failure (e.g. a CUDA error): report it, keep what was found.
    OMPL_ERROR("%s: steering failed: %s", getName().c_str(), e.what());
    return std::isfinite(bestCost_.load()) ? ob::PlannerStatus::EXACT_SOLUTION : ob::PlannerStatus::CRASH;
  }
  OMPL_INFORM("%s: %zu rounds, %zu vertices, %zu edges, best cost %g", getName().c_str(), rounds_.size(),
              states_.size(), edgeCount_, bestCost_.load());
  return std::isfinite(bestCost_.load()) ? ob::PlannerStatus::EXACT_SOLUTION : ob::PlannerStatus::TIMEOUT;
}

bool BatchPRMstar::runRound(const ob::PlannerTerminationCondition& ptc) {
  // 1. This round's samples: n_0 growth^r, capped. Sampled before anything joins the roadmap,
  // so that a round stopped here leaves no vertex without its candidate edges.
  const double wanted = std::min(static_cast<double>(maxRoundSamples_),
                                 std::round(initialSamples_ * std::pow(growthFactor_, static_cast<double>(rounds_.size()))));
  const std::size_t m = static_cast<std::size_t>(std::max(1.0, wanted));
  const Clock::time_point roundStart = Clock::now();
  std::vector<ob::State*> fresh;
  fresh.reserve(m);
  ob::State* scratch = si_->allocState();
  const double c = bestCost_.load();
  const bool informed = informed_ && heuristicFactor_ > 0 && informedSampler_ && std::isfinite(c);
  // Near the best path: the first pathBias of the round's samples (a fixed count, so that the
  // share does not depend on how often either kind is rejected).
  const std::size_t nearPath =
      std::isfinite(c) && !pathPoses_.empty() ? static_cast<std::size_t>(std::floor(pathBias_ * static_cast<double>(m))) : 0;
  const double sigma = 0.5 * space_->rho();
  const auto samplePath = [&](ob::State* s) {
    const steer::Pose& o = pathPoses_[rng_.uniformInt(0, static_cast<int>(pathPoses_.size()) - 1)];
    const steer::Pose p{o[0] + rng_.gaussian(0, sigma), o[1] + rng_.gaussian(0, sigma), o[2] + rng_.gaussian(0, 0.3)};
    if (informed && !(informedSampler_->bound(p) < c)) return false;
    steer::setSe2Pose(*space_, s, p);  // heading wrapped; a position out of bounds fails below
    return si_->satisfiesBounds(s) && si_->isValid(s);
  };
  std::size_t pathFailures = 0, drawnNearPath = 0;  // failures in a row: past 1000, the rest of the round samples as usual
  while (fresh.size() < m && !ptc) {
    const bool nearThePath = fresh.size() < nearPath && pathFailures < 1000;
    const bool ok = nearThePath ? samplePath(scratch)
                    : informed  ? informedSampler_->sample(scratch, c, 64)
                                : sampler_->sample(scratch);
    if (nearThePath) pathFailures = ok ? 0 : pathFailures + 1;
    if (ok && nearThePath) ++drawnNearPath;
    if (ok) {
      fresh.push_back(scratch);
      scratch = si_->allocState();
    }
  }
  si_->freeState(scratch);
  if (fresh.size() < m) {
    for (ob::State* s : fresh) si_->freeState(s);
    return false;
  }

  const double sampleSeconds = std::chrono::duration<double>(Clock::now() - roundStart).count();

  // 2. New vertices and their candidate edges by the Dubins lower bound, both directions.
  std::vector<std::size_t> freshIds = std::move(pendingIds_);
  pendingIds_.clear();
  for (ob::State* s : fresh) {
    states_.push_back(s);
    out_.emplace_back();
    freshIds.push_back(neighbors_.add(steer::DubinsCarSpace::pose(s)));
  }
  vertexCount_ = states_.size();
  const std::size_t k = detail::kNearestCount(kFactor_, si_->getStateDimension(), states_.size());
  std::vector<char> isStart(states_.size(), 0);
  for (std::size_t id : startIds_) isStart[id] = 1;
  // Nothing needs to reach a start (a path through it is never better than one from it) or
  // leave the goal (paths end there).
  const auto useful = [&](std::size_t from, std::size_t to) { return !isStart[to] && from != goalId_; };
  std::unordered_set<std::uint64_t> seen;
  std::vector<std::pair<std::size_t, std::size_t>> candidates;
  std::vector<steer::PosePair> pairs;
  // With a path of cost c, an edge helps only if a path through it can beat c by the bound.
  std::size_t pruned = 0;
  if (informedSampler_) {
    for (std::size_t v = lbFrom_.size(); v < states_.size(); ++v) {
      const steer::Pose p = neighbors_.pose(v);
      lbFrom_.push_back(isStart[v] ? 0.0 : informedSampler_->fromStart(p));
      lbTo_.push_back(v == goalId_ ? 0.0 : informedSampler_->toGoal(p));
    }
  }
  const auto promising = [&](std::size_t from, std::size_t to, double bound) {
    return !informed || lbFrom_[from] + heuristicFactor_ * bound + lbTo_[to] < c;
  };
  const auto propose = [&](std::size_t from, std::size_t to, double bound) {
    if (!useful(from, to) || !seen.insert(detail::edgeKey(from, to)).second) return;
    if (!promising(from, to, bound)) {
      ++pruned;
      return;
    }
    candidates.emplace_back(from, to);
    pairs.push_back({neighbors_.pose(from), neighbors_.pose(to)});
  };
  // The searches only read the neighbour grid: all cores at once, proposed in order after.
  std::vector<std::vector<detail::Neighbor>> outs(freshIds.size()), ins(freshIds.size());
  parallelFor(0, freshIds.size(), detail::kMinSearchesPerThread, [&](std::size_t i) {
    neighbors_.nearest(neighbors_.pose(freshIds[i]), k, k, &outs[i], &ins[i]);
  });
  for (std::size_t i = 0; i < freshIds.size(); ++i) {
    const std::size_t v = freshIds[i];
    for (const detail::Neighbor& n : outs[i]) propose(v, n.id, n.bound);
    for (const detail::Neighbor& n : ins[i]) propose(n.id, v, n.bound);
  }

  // 3. One batch for the whole round; certified edges join the roadmap.
  PrmRound round;
  round.samples = m;
  round.candidateEdges = pairs.size();
  round.informed = informed;
  round.pathSamples = drawnNearPath;
  round.pruned = pruned;
  const steer::SteerStats before = steer_->stats();
  const Clock::time_point t0 = Clock::now();
  std::vector<steer::SteerEdge> results = steer_->steer(pairs);
  round.steerSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
  const steer::SteerStats after = steer_->stats();
  round.solveSeconds = after.solveSeconds - before.solveSeconds;
  round.checkSeconds = after.checkSeconds - before.checkSeconds;
  round.checkDeviceSeconds = after.checkDeviceSeconds - before.checkDeviceSeconds;
  edgesSolved_ += pairs.size();
  for (std::size_t i = 0; i < results.size(); ++i) {
    if (!results[i].cert.certified) continue;
    Edge e;
    e.to = candidates[i].second;
    e.cost = results[i].result.cost;
    e.trajectory = std::make_shared<const Trajectory>(std::move(results[i].result.trajectory));
    out_[candidates[i].first].push_back(std::move(e));
    ++round.certifiedEdges;
  }
  edgeCount_ += round.certifiedEdges;

  // 4. Search; keep the better path.
  std::vector<EdgeRef> path;
  double cost = 0;
  denseRejected_ = 0;
  const Clock::time_point searchStart = Clock::now();
  if (searchBestPath(&path, &cost) && cost < bestCost_.load()) {
    bestCost_ = cost;
    reportPath(path, cost);
  }
  round.searchSeconds = std::chrono::duration<double>(Clock::now() - searchStart).count();
  round.sampleSeconds = sampleSeconds;
  round.vertices = states_.size();
  round.edges = edgeCount_;
  round.bestCost = bestCost_.load();
  round.denseRejected = denseRejected_;
  round.seconds = std::chrono::duration<double>(Clock::now() - roundStart).count();
  rounds_.push_back(round);
  roundCount_ = rounds_.size();
  OMPL_DEBUG("%s: round %zu: %zu samples, %zu candidates, %zu certified (%.3f s), best cost %g", getName().c_str(),
             rounds_.size(), m, round.candidateEdges, round.certifiedEdges, round.steerSeconds, round.bestCost);
  return true;
}

bool BatchPRMstar::astar(std::vector<EdgeRef>* path, double* cost) const {
  const std::size_t n = states_.size();
  const double inf = std::numeric_limits<double>::infinity();
  const steer::Pose goal = neighbors_.pose(goalId_);
  std::vector<double> g(n, inf), h(n, -1.0);
  std::vector<EdgeRef> via(n);
  const auto heuristic = [&](std::size_t v) {
    if (h[v] < 0) h[v] = v == goalId_ ? 0.0 : heuristicFactor_ * neighbors_.bound(neighbors_.pose(v), goal);
    return h[v];
  };
  using Item = std::pair<double, std::size_t>;  // (g + h, vertex)
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  for (std::size_t s : startIds_) {
    g[s] = 0;
    open.emplace(heuristic(s), s);
  }
  while (!open.empty()) {
    const auto [f, v] = open.top();
    open.pop();
    if (f > g[v] + heuristic(v)) continue;  // stale entry: v was reached more cheaply since
    if (v == goalId_) break;
    for (std::size_t i = 0; i < out_[v].size(); ++i) {
      const Edge& e = out_[v][i];
      if (e.denseCheck == 2) continue;
      const double ng = g[v] + e.cost;
      if (ng < g[e.to]) {  // also reopens a closed vertex (only if the heuristic is inconsistent)
        g[e.to] = ng;
        via[e.to] = EdgeRef{v, i};
        open.emplace(ng + heuristic(e.to), e.to);
      }
    }
  }
  if (!std::isfinite(g[goalId_])) return false;
  // Back from the goal to the start it was reached from (starts have no in-edges).
  std::vector<char> isStart(n, 0);
  for (std::size_t s : startIds_) isStart[s] = 1;
  path->clear();
  for (std::size_t v = goalId_; !isStart[v]; v = via[v].from) path->push_back(via[v]);
  std::reverse(path->begin(), path->end());
  *cost = g[goalId_];
  return true;
}

bool BatchPRMstar::searchBestPath(std::vector<EdgeRef>* path, double* cost) {
  const double dt = pathStep_ / space_->car().speed;
  for (;;) {
    if (!astar(path, cost)) return false;
    bool allValid = true;
    for (const EdgeRef& r : *path) {
      Edge& e = out_[r.from][r.index];
      if (e.denseCheck == 0) e.denseCheck = detail::denseStatesValid(*si_, *space_, *e.trajectory, dt) ? 1 : 2;
      if (e.denseCheck == 2) {
        allValid = false;
        --edgeCount_;
        ++denseRejected_;
        OMPL_DEBUG("%s: edge %zu -> %zu is certified by BatchSteer but a dense state is invalid in the "
                   "SpaceInformation; dropped",
                   getName().c_str(), r.from, e.to);
      }
    }
    if (allValid) return true;
  }
}

void BatchPRMstar::reportPath(const std::vector<EdgeRef>& path, double cost) {
  std::vector<const ob::State*> vertices{states_[path.front().from]};
  std::vector<const Trajectory*> edges;
  std::vector<std::shared_ptr<const Trajectory>> kept;
  for (const EdgeRef& r : path) {
    const Edge& e = out_[r.from][r.index];
    vertices.push_back(states_[e.to]);
    edges.push_back(e.trajectory.get());
    kept.push_back(e.trajectory);
  }
  bestEdges_.set(std::move(kept));
  pathPoses_.clear();
  const double dt = pathStep_ / space_->car().speed;
  for (const Trajectory* t : edges)
    for (double time : detail::denseTimes(*t, dt)) {
      const std::array<double, 3> q = t->stateAt(time);
      pathPoses_.push_back({q[0], q[1], q[2]});
    }
  detail::reportSolution(this, pdef_, opt_, detail::solutionPath(si_, vertices, edges, pathStep_ / space_->car().speed),
                         vertices, cost);
}

void BatchPRMstar::getPlannerData(ob::PlannerData& data) const {
  ob::Planner::getPlannerData(data);
  for (std::size_t id : startIds_) data.addStartVertex(ob::PlannerDataVertex(states_[id]));
  if (haveGoal_) data.addGoalVertex(ob::PlannerDataVertex(states_[goalId_]));
  for (const ob::State* s : states_) data.addVertex(ob::PlannerDataVertex(s));
  for (std::size_t a = 0; a < out_.size(); ++a)
    for (const Edge& e : out_[a])
      if (e.denseCheck != 2)
        data.addEdge(ob::PlannerDataVertex(states_[a]), ob::PlannerDataVertex(states_[e.to]), ob::PlannerDataEdge(),
                     ob::Cost(e.cost));
  data.properties["rounds INTEGER"] = std::to_string(rounds_.size());
  data.properties["edges solved INTEGER"] = std::to_string(edgesSolved_.load());
}

}  // namespace gto::planners
