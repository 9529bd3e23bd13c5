// Shared parts of the batch planners: input checks, Dubins k-nearest, dense edge checks and
// solution paths.
#include "planners/planner_common.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <ompl/base/goals/GoalState.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/util/Console.h>
#include <ompl/util/Exception.h>

#include "gto/steer/optimized_adapter.h"

namespace gto::planners::detail {

namespace ob = ompl::base;

double kNearestConstant(unsigned dimension) {
  return std::exp(1.0) * (1.0 + 1.0 / static_cast<double>(std::max(1u, dimension)));
}

std::size_t kNearestCount(double factor, unsigned dimension, std::size_t n) {
  const double k = std::ceil(factor * kNearestConstant(dimension) * std::log(static_cast<double>(std::max<std::size_t>(n, 1))));
  return k >= 1 ? static_cast<std::size_t>(k) : 1;
}

const steer::DubinsCarSpace& checkSpaceAndSteer(const std::string& planner, const ob::SpaceInformationPtr& si,
                                                const steer::BatchSteer* steer) {
  if (!si) throw ompl::Exception(planner, "no SpaceInformation");
  if (steer == nullptr) throw ompl::Exception(planner, "no BatchSteer (null)");
  const auto* space = dynamic_cast<const steer::DubinsCarSpace*>(si->getStateSpace().get());
  if (space == nullptr)
    throw ompl::Exception(planner, "the state space '" + si->getStateSpace()->getName() +
                                       "' is not a gto::steer::DubinsCarSpace (the car's SE(2) with its "
                                       "Dubins lower bound)");
  const DubinsCar& car = steer->car();
  if (space->car().rho != car.rho || space->car().speed != car.speed)
    throw ompl::Exception(planner, "the DubinsCarSpace's car (rho " + std::to_string(space->car().rho) + " m, speed " +
                                       std::to_string(space->car().speed) + " m/s) differs from BatchSteer's (rho " +
                                       std::to_string(car.rho) + " m, speed " + std::to_string(car.speed) + " m/s)");
  if (steer->config().solve.cost != CostKind::kPathLength)
    throw ompl::Exception(planner, "BatchSteer must optimize path length (SolveOptions::cost = kPathLength): the "
                                   "planner adds edge costs as lengths");
  return *space;
}

void refuseParameter(const std::string& planner, const std::string& name, const std::string& rule, double value) {
  std::ostringstream msg;
  msg << planner << ": " << name << " must be " << rule << " (got " << value << ")";
  throw std::invalid_argument(msg.str());
}

ProblemStates checkProblem(const std::string& planner, const ob::SpaceInformationPtr& si,
                           const ob::ProblemDefinitionPtr& pdef) {
  ProblemStates out;
  if (!pdef) {
    OMPL_ERROR("%s: no problem definition set", planner.c_str());
    out.status = ob::PlannerStatus::ABORT;
    return out;
  }
  if (!pdef->getGoal()) {
    OMPL_ERROR("%s: no goal set", planner.c_str());
    out.status = ob::PlannerStatus::INVALID_GOAL;
    return out;
  }
  const auto* goal = dynamic_cast<const ob::GoalState*>(pdef->getGoal().get());
  if (goal == nullptr) {
    OMPL_ERROR("%s: the goal must be an ompl::base::GoalState (one goal pose to connect to)", planner.c_str());
    out.status = ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE;
    return out;
  }
  const ob::State* g = goal->getState();
  if (g == nullptr || !si->satisfiesBounds(g) || !si->isValid(g)) {
    OMPL_ERROR("%s: the goal state is %s", planner.c_str(),
               g == nullptr ? "not set" : (!si->satisfiesBounds(g) ? "out of bounds" : "invalid"));
    out.status = ob::PlannerStatus::INVALID_GOAL;
    return out;
  }
  const steer::Pose p = steer::DubinsCarSpace::pose(g);
  if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
    OMPL_ERROR("%s: the goal state is not finite", planner.c_str());
    out.status = ob::PlannerStatus::INVALID_GOAL;
    return out;
  }
  out.goal = g;
  return out;
}

ob::OptimizationObjectivePtr pathLengthObjective(const std::string& planner, const ob::SpaceInformationPtr& si,
                                                 const ob::ProblemDefinitionPtr& pdef) {
  const ob::OptimizationObjectivePtr& given = pdef->getOptimizationObjective();
  if (given && (dynamic_cast<const ob::PathLengthOptimizationObjective*>(given.get()) != nullptr ||
                dynamic_cast<const steer::OptimizedCostObjective*>(given.get()) != nullptr))
    return given;
  auto own = std::make_shared<ob::PathLengthOptimizationObjective>(si);
  if (given) {
    OMPL_WARN("%s: minimizes path length only; the problem's objective '%s' is not used (costs are reported as "
              "path length [m])",
              planner.c_str(), given->getDescription().c_str());
  } else {
    OMPL_INFORM("%s: no optimization objective specified; defaulting to path length", planner.c_str());
    pdef->setOptimizationObjective(own);
  }
  return own;
}

// ---- DubinsNeighbors --------------------------------------------------------------------------

DubinsNeighbors::DubinsNeighbors(double rho) : rho_(rho), cell_(rho) {}

void DubinsNeighbors::clear() {
  poses_.clear();
  cells_.clear();
  iMin_ = jMin_ = 0;
  iMax_ = jMax_ = -1;
}

int DubinsNeighbors::cellOf(double v) const {
  // Clamped so that a far-off (but finite) pose cannot overflow the cell index.
  const double c = std::floor(v / cell_);
  return static_cast<int>(std::max(-1e9, std::min(1e9, c)));
}

std::uint64_t DubinsNeighbors::cellKey(int i, int j) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)) << 32) | static_cast<std::uint32_t>(j);
}

void DubinsNeighbors::appendCell(int i, int j, std::vector<std::size_t>* ids) const {
  const auto it = cells_.find(cellKey(i, j));
  if (it != cells_.end()) ids->insert(ids->end(), it->second.begin(), it->second.end());
}

std::size_t DubinsNeighbors::add(const steer::Pose& p) {
  poses_.push_back(p);
  const std::size_t id = poses_.size() - 1;
  const int i = cellOf(p[0]), j = cellOf(p[1]);
  cells_[cellKey(i, j)].push_back(id);
  if (iMax_ < iMin_) {
    iMin_ = iMax_ = i;
    jMin_ = jMax_ = j;
  } else {
    iMin_ = std::min(iMin_, i);
    iMax_ = std::max(iMax_, i);
    jMin_ = std::min(jMin_, j);
    jMax_ = std::max(jMax_, j);
  }
  return id;
}

double DubinsNeighbors::bound(const steer::Pose& a, const steer::Pose& b) const {
  const DubinsPath<double> p = steer::analyticDubinsPath(a, b, rho_);
  return p.valid ? p.length() : std::numeric_limits<double>::infinity();
}

namespace {

/// Sorts v by bound (ties by id, for determinism) and keeps the first k.
void keepSmallest(std::vector<Neighbor>* v, std::size_t k) {
  const auto less = [](const Neighbor& a, const Neighbor& b) { return a.bound < b.bound || (a.bound == b.bound && a.id < b.id); };
  if (v->size() > k) {
    std::nth_element(v->begin(), v->begin() + static_cast<std::ptrdiff_t>(k), v->end(), less);
    v->resize(k);
  }
  std::sort(v->begin(), v->end(), less);
}

}  // namespace

void DubinsNeighbors::nearest(const steer::Pose& q, std::size_t kOut, std::size_t kIn, std::vector<Neighbor>* out,
                              std::vector<Neighbor>* in) const {
  if (out != nullptr) out->clear();
  if (in != nullptr) in->clear();
  if (kOut == 0 && kIn == 0) return;
  if (poses_.empty()) return;
  std::vector<Neighbor> outAll, inAll;
  std::vector<std::size_t> ids;
  // Bounds of both directions for the ids within Euclidean distance rOut (out) or rIn (in) of
  // q (the Dubins length is at least the Euclidean distance, so no other id can be below the
  // radius); equal poses left out. The candidates' bounds (step 1 below) are kept, sorted by
  // id, for step 2, whose radius search finds most of them again.
  struct Known {
    std::size_t id;
    double out, in;
  };
  std::vector<Known> known, found;
  const auto evaluate = [&](double rOut, double rIn) {
    outAll.clear();
    inAll.clear();
    found.clear();
    for (std::size_t id : ids) {
      const steer::Pose& p = poses_[id];
      if (steer::sameDubinsPose(q, p, rho_)) continue;
      const double e = std::hypot(p[0] - q[0], p[1] - q[1]);
      const bool wantOut = kOut > 0 && e <= rOut, wantIn = kIn > 0 && e <= rIn;
      if (!wantOut && !wantIn) continue;
      const auto it = std::lower_bound(known.begin(), known.end(), id,
                                       [](const Known& a, std::size_t b) { return a.id < b; });
      const bool hit = it != known.end() && it->id == id;
      Known k{id, 0.0, 0.0};
      if (wantOut) outAll.push_back({id, k.out = hit ? it->out : bound(q, p)});
      if (wantIn) inAll.push_back({id, k.in = hit ? it->in : bound(p, q)});
      found.push_back(k);
    }
  };
  const int ci = cellOf(q[0]), cj = cellOf(q[1]);
  // Rings of cells around q's up to Chebyshev distance r; the whole occupied range once r
  // reaches it.
  const auto coversAll = [&](int r) {
    return ci - r <= iMin_ && ci + r >= iMax_ && cj - r <= jMin_ && cj + r >= jMax_;
  };
  const auto appendRing = [&](int r) {
    if (r == 0) {
      appendCell(ci, cj, &ids);
      return;
    }
    for (int i = ci - r; i <= ci + r; ++i) {
      appendCell(i, cj - r, &ids);
      appendCell(i, cj + r, &ids);
    }
    for (int j = cj - r + 1; j <= cj + r - 1; ++j) {
      appendCell(ci - r, j, &ids);
      appendCell(ci + r, j, &ids);
    }
  };
  // 1. Candidates: rings until they hold 4k + 1 poses (vertices behind the query or facing
  // away are Dubins-far, up to about 2 pi rho, even when close: more candidates give a k-th
  // bound nearer the true one; one more for the query's own pose).
  const double inf = std::numeric_limits<double>::infinity();
  const std::size_t k = std::max(kOut, kIn), want = std::min(4 * k + 1, poses_.size());
  // Past as many cells as poses, a scan of all poses is cheaper (sparse, far-flung poses).
  const auto allIds = [&] {
    ids.resize(poses_.size());
    for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = i;
  };
  const double cellBudget = 4.0 * static_cast<double>(poses_.size()) + 64.0;
  int ring = 0;
  bool all = false;
  for (;; ++ring) {
    appendRing(ring);
    if (ids.size() >= want) break;
    if (coversAll(ring) || (2.0 * ring + 3) * (2.0 * ring + 3) > cellBudget) {
      all = true;
      break;
    }
  }
  if (all) {  // every pose is a candidate: rank them all
    allIds();
    evaluate(inf, inf);
  } else {
    evaluate(inf, inf);
    known = found;  // both bounds of every candidate (step 1 wants both directions)
    std::sort(known.begin(), known.end(), [](const Known& a, const Known& b) { return a.id < b.id; });
    // 2. The k-th bound of each direction is at least the true k-th; a vertex below it has a
    // Euclidean distance below it too. Without k candidates in a direction, all are needed.
    double rOut = inf, rIn = inf;
    if (outAll.size() >= kOut && inAll.size() >= kIn) {
      if (kOut > 0) {
        keepSmallest(&outAll, kOut);
        rOut = outAll.back().bound;
      }
      if (kIn > 0) {
        keepSmallest(&inAll, kIn);
        rIn = inAll.back().bound;
      }
    }
    const double radius = std::max(kOut > 0 ? rOut : 0.0, kIn > 0 ? rIn : 0.0);
    ids.clear();
    // Every occupied cell that can hold a point within radius of q, unless they are more
    // than a scan of all poses costs.
    const int i0 = std::max(cellOf(q[0] - radius), iMin_), i1 = std::min(cellOf(q[0] + radius), iMax_);
    const int j0 = std::max(cellOf(q[1] - radius), jMin_), j1 = std::min(cellOf(q[1] + radius), jMax_);
    if (std::isfinite(radius) && (i1 - i0 + 1.0) * (j1 - j0 + 1.0) <= cellBudget) {
      for (int i = i0; i <= i1; ++i)
        for (int j = j0; j <= j1; ++j) appendCell(i, j, &ids);
    } else {
      allIds();
    }
    evaluate(rOut, rIn);
  }
  if (out != nullptr && kOut > 0) {
    keepSmallest(&outAll, kOut);
    *out = std::move(outAll);
  }
  if (in != nullptr && kIn > 0) {
    keepSmallest(&inAll, kIn);
    *in = std::move(inAll);
  }
}


// ---- Dense states and solution paths ----------------------------------------------------------

std::vector<double> denseTimes(const Trajectory& trajectory, double dt) {
  std::vector<double> times;
  if (trajectory.times.empty()) return times;
  const double tf = trajectory.times.back();
  for (std::size_t k = 0; static_cast<double>(k) * dt < tf; ++k) times.push_back(static_cast<double>(k) * dt);
  times.push_back(tf);
  return times;
}

bool denseStatesValid(const ob::SpaceInformation& si, const steer::DubinsCarSpace& space, const Trajectory& trajectory,
                      double dt) {
  const std::vector<double> times = denseTimes(trajectory, dt);
  ob::State* s = si.allocState();
  bool ok = true;
  for (std::size_t i = 1; ok && i + 1 < times.size(); ++i) {
    space.setPose(s, trajectory.stateAt(times[i]));
    ok = si.satisfiesBounds(s) && si.isValid(s);
  }
  si.freeState(s);
  return ok;
}

std::shared_ptr<ompl::geometric::PathGeometric> solutionPath(const ob::SpaceInformationPtr& si,
                                                             const std::vector<const ob::State*>& vertices,
                                                             const std::vector<const Trajectory*>& edges, double dt) {
  auto path = std::make_shared<OptimizedPath>(si);
  path->append(vertices.front());
  double length = 0, maxSpeed = 0;
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const ompl::geometric::PathGeometric dense = steer::toPathGeometric(si, *edges[i], dt);
    // States 1 .. n-2 are the edge's interior; the joint is the vertex itself.
    for (std::size_t j = 1; j + 1 < dense.getStateCount(); ++j) path->append(dense.getState(j));
    path->append(vertices[i + 1]);
    length += edges[i]->speed * edges[i]->times.back();
    maxSpeed = std::max(maxSpeed, edges[i]->speed);
  }
  // The Hermite spline's speed stays within a few per mille of v (the collocation error), and
  // the joints are the vertices, within rounding of the end knots: 10% and 1 mm are margins
  // for that, small against a missing piece of path.
  path->seal(length, 1.1 * maxSpeed * dt + 1e-3);
  return path;
}

void reportSolution(const ob::Planner* planner, const ob::ProblemDefinitionPtr& pdef,
                    const ob::OptimizationObjectivePtr& opt,
                    const std::shared_ptr<ompl::geometric::PathGeometric>& path,
                    const std::vector<const ob::State*>& vertices, double cost) {
  ob::PlannerSolution sol(path);
  sol.setPlannerName(planner->getName());
  sol.setOptimized(opt, ob::Cost(cost), opt->isSatisfied(ob::Cost(cost)));
  pdef->addSolutionPath(sol);
  if (const auto& callback = pdef->getIntermediateSolutionCallback()) callback(planner, vertices, ob::Cost(cost));
}

void BestEdges::set(std::vector<std::shared_ptr<const Trajectory>> edges) {
  const std::lock_guard<std::mutex> lock(mutex_);
  edges_ = std::move(edges);
}

std::vector<Trajectory> BestEdges::get() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<Trajectory> out;
  out.reserve(edges_.size());
  for (const auto& e : edges_) out.push_back(*e);
  return out;
}

void BestEdges::clear() {
  const std::lock_guard<std::mutex> lock(mutex_);
  edges_.clear();
}

}  // namespace gto::planners::detail

namespace gto::planners {

namespace ob = ompl::base;

void OptimizedPath::seal(double trajectoryLength, double maxHop) {
  snapshot_.clear();
  for (const ob::State* st : states_) snapshot_.push_back(steer::DubinsCarSpace::pose(st));
  length_ = trajectoryLength;
  maxHop_ = maxHop;
}

bool OptimizedPath::sealed() const {
  if (snapshot_.empty() || snapshot_.size() != states_.size()) return false;
  for (std::size_t i = 0; i < states_.size(); ++i)
    if (steer::DubinsCarSpace::pose(states_[i]) != snapshot_[i]) return false;
  return true;
}

double OptimizedPath::length() const { return sealed() ? length_ : PathGeometric::length(); }

bool OptimizedPath::check() const {
  if (!sealed()) return PathGeometric::check();
  for (std::size_t i = 0; i < states_.size(); ++i) {
    if (!si_->satisfiesBounds(states_[i]) || !si_->isValid(states_[i])) return false;
    if (i > 0 && std::hypot(snapshot_[i][0] - snapshot_[i - 1][0], snapshot_[i][1] - snapshot_[i - 1][1]) > maxHop_)
      return false;
  }
  return true;
}

}  // namespace gto::planners

namespace gto::planners::detail {
}  // namespace gto::planners::detail

namespace gto::planners::detail {

InformedSampler::InformedSampler(const ob::SpaceInformationPtr& si, double rho, std::vector<steer::Pose> starts,
                                 steer::Pose goal, double factor)
    : si_(si),
      space_(si->getStateSpace()->as<steer::DubinsCarSpace>()),
      rho_(rho),
      factor_(factor),
      starts_(std::move(starts)),
      goal_(goal) {
  if (!(factor > 0 && factor <= 1)) throw std::invalid_argument("InformedSampler: factor must be in (0, 1]");
  if (starts_.empty()) throw std::invalid_argument("InformedSampler: no start pose");
  const ob::RealVectorBounds& b = space_->getBounds();
  xmin_ = b.low[0];
  xmax_ = b.high[0];
  ymin_ = b.low[1];
  ymax_ = b.high[1];
}

double InformedSampler::fromStart(const steer::Pose& p) const {
  double best = std::numeric_limits<double>::infinity();
  for (const steer::Pose& s : starts_) {
    const DubinsPath<double> d = steer::analyticDubinsPath(s, p, rho_);
    if (d.valid) best = std::min(best, d.length());
  }
  return factor_ * best;
}

double InformedSampler::toGoal(const steer::Pose& p) const {
  const DubinsPath<double> d = steer::analyticDubinsPath(p, goal_, rho_);
  return d.valid ? factor_ * d.length() : std::numeric_limits<double>::infinity();
}

double InformedSampler::bound(const steer::Pose& p) const { return fromStart(p) + toGoal(p); }

bool InformedSampler::sample(ob::State* state, double c, std::size_t maxTries) {
  // Positions: within Euclidean sum sumDist of a start's and the goal's positions.
  const double sumDist = c / factor_;
  const auto inEllipse = [&](const steer::Pose& s, double x, double y) {
    return std::hypot(x - s[0], y - s[1]) + std::hypot(x - goal_[0], y - goal_[1]) < sumDist;
  };
  // The ellipses of c: computed once per cost, not per call (a round samples one cost).
  if (!(ellipsesFor_ == c)) {
    ellipsesFor_ = c;
    ellipses_.assign(starts_.size(), Ellipse{});
    ellipseArea_ = 0;
    for (std::size_t i = 0; i < starts_.size(); ++i) {
      const steer::Pose& s = starts_[i];
      Ellipse& el = ellipses_[i];
      const double d = std::hypot(goal_[0] - s[0], goal_[1] - s[1]);
      const double ang = std::atan2(goal_[1] - s[1], goal_[0] - s[0]);
      el.cosA = std::cos(ang);
      el.sinA = std::sin(ang);
      el.cx = 0.5 * (s[0] + goal_[0]);
      el.cy = 0.5 * (s[1] + goal_[1]);
      if (sumDist > d) {
        el.a = sumDist / 2;
        el.b = std::sqrt(el.a * el.a - d * d / 4);
        el.area = M_PI * el.a * el.b;
        ellipseArea_ += el.area;
      }
    }
  }
  const double ellipseArea = ellipseArea_;
  const double boxArea = (xmax_ - xmin_) * (ymax_ - ymin_);
  const bool fromBox = !(ellipseArea < boxArea);  // also when c is infinite
  for (std::size_t t = 0; t < maxTries; ++t) {
    ++draws_;
    double x, y;
    if (fromBox) {
      x = rng_.uniformReal(xmin_, xmax_);
      y = rng_.uniformReal(ymin_, ymax_);
    } else {
      if (!(ellipseArea > 0)) return false;  // c at or below every start's distance to the goal
      // An ellipse in proportion to its area, a uniform point in it (unit disc, scaled, turned).
      double pick = rng_.uniformReal(0, ellipseArea);
      std::size_t i = 0;
      while (i + 1 < starts_.size() && (ellipses_[i].area == 0 || pick >= ellipses_[i].area)) {
        pick -= ellipses_[i].area;
        ++i;
      }
      const Ellipse& el = ellipses_[i];
      const double r = std::sqrt(rng_.uniform01()), phi = rng_.uniformReal(-M_PI, M_PI);
      const double u = el.a * r * std::cos(phi), v = el.b * r * std::sin(phi);
      x = el.cx + el.cosA * u - el.sinA * v;
      y = el.cy + el.sinA * u + el.cosA * v;
      if (x < xmin_ || x > xmax_ || y < ymin_ || y > ymax_) continue;
      if (starts_.size() > 1) {
        std::size_t holding = 0;
        for (const steer::Pose& q : starts_) holding += inEllipse(q, x, y) ? 1 : 0;
        if (holding > 1 && rng_.uniform01() * static_cast<double>(holding) >= 1.0) continue;
      }
    }
    const steer::Pose p{x, y, rng_.uniformReal(-M_PI, M_PI)};
    if (!(bound(p) < c)) continue;
    steer::setSe2Pose(*space_, state, p);
    if (!si_->satisfiesBounds(state) || !si_->isValid(state)) continue;
    ++accepted_;
    return true;
  }
  return false;
}

}  // namespace gto::planners::detail
