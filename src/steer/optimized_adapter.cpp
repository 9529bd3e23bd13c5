// The stock-planner adapter: optimized interpolation, certified motions, optimized costs.
#include "gto/steer/optimized_adapter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/util/Console.h>

#include "gto/env/clearance.h"

namespace gto::steer {

namespace {

bool finitePose(const Pose& p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

/// An uncertified edge for a batch-wide failure (the exception's message kept).
SteerEdge failedEdge(const BatchSteer& steer, const std::exception& e) {
  OMPL_ERROR("BatchSteer failed: %s", e.what());
  SteerEdge edge;
  edge.result.status = EdgeStatus::kNumericalFailure;
  edge.result.message = e.what();
  edge.cert = steer.certify(edge.result);
  return edge;
}

/// The edges a -> b and b -> a, in one batch. Never throws.
std::vector<SteerEdge> steerBothWays(BatchSteer& steer, const Pose& a, const Pose& b) {
  const PosePair pairs[2] = {{a, b}, {b, a}};
  try {
    return steer.steer(Span<const PosePair>(pairs, 2));
  } catch (const std::exception& e) {
    const SteerEdge f = failedEdge(steer, e);
    return {f, f};
  }
}

SteerEdge steerPoses(BatchSteer& steer, const Pose& a, const Pose& b) {
  try {
    return steer.steerOne(a, b);
  } catch (const std::exception& e) {
    return failedEdge(steer, e);
  }
}

/// The SE(2) space of si, after the checks every adapter class makes.
const ompl::base::SE2StateSpace& checkedSpace(const ompl::base::SpaceInformationPtr& si,
                                              const std::shared_ptr<BatchSteer>& steer, const char* who) {
  if (!steer) throw std::invalid_argument(std::string(who) + ": the BatchSteer is null");
  if (!si) throw std::invalid_argument(std::string(who) + ": the SpaceInformation is null");
  const auto* space = dynamic_cast<const ompl::base::SE2StateSpace*>(si->getStateSpace().get());
  if (space == nullptr) throw std::invalid_argument(std::string(who) + ": the state space is not SE(2)");
  if (const auto* car = dynamic_cast<const DubinsCarSpace*>(space))
    if (car->rho() != steer->car().rho)
      throw std::invalid_argument(std::string(who) + ": the space's turning radius (" + std::to_string(car->rho()) +
                                  ") is not the BatchSteer's (" + std::to_string(steer->car().rho) + ")");
  return *space;
}

/// A state of si freed on scope exit.
class ScratchState {
 public:
  explicit ScratchState(const ompl::base::SpaceInformation& si) : si_(si), state_(si.allocState()) {}
  ~ScratchState() { si_.freeState(state_); }
  ScratchState(const ScratchState&) = delete;
  ScratchState& operator=(const ScratchState&) = delete;
  ompl::base::State* get() const { return state_; }

 private:
  const ompl::base::SpaceInformation& si_;
  ompl::base::State* state_;
};

}  // namespace

SteerEdge steerStates(BatchSteer& steer, const ompl::base::State* from, const ompl::base::State* to) {
  return steerPoses(steer, DubinsCarSpace::pose(from), DubinsCarSpace::pose(to));
}

// ---- OptimizedDubinsSpace --------------------------------------------------------------------

namespace {
/// The car of steer; checked in each base-constructor argument, whose order is unspecified.
const DubinsCar& checkedCar(const std::shared_ptr<BatchSteer>& steer) {
  if (!steer) throw std::invalid_argument("OptimizedDubinsSpace: the BatchSteer is null");
  return steer->car();
}
}  // namespace

OptimizedDubinsSpace::OptimizedDubinsSpace(std::shared_ptr<BatchSteer> steer)
    : DubinsCarSpace(checkedCar(steer).rho, checkedCar(steer).speed), steer_(std::move(steer)) {
  setName("OptimizedDubinsCar" + getName());
}

SteerEdge OptimizedDubinsSpace::edge(const ompl::base::State* from, const ompl::base::State* to) const {
  return steerStates(*steer_, from, to);
}

void OptimizedDubinsSpace::interpolate(const ompl::base::State* from, const ompl::base::State* to, double t,
                                       ompl::base::State* state) const {
  const Pose a = pose(from), b = pose(to);  // before state (maybe from or to) is written
  if (!(t > 0) || t >= 1 || !finitePose(a) || !finitePose(b) || sameDubinsPose(a, b, rho())) {
    DubinsCarSpace::interpolate(from, to, t, state);  // exact ends; nothing to steer
    return;
  }
  const SteerEdge e = steerPoses(*steer_, a, b);
  if (!e.cert.certified) {
    DubinsCarSpace::interpolate(from, to, t, state);
    return;
  }
  const Trajectory& tr = e.trajectory();
  setPose(state, tr.stateAt(t * tr.times.back()));
}

// ---- OptimizedMotionValidator ----------------------------------------------------------------

OptimizedMotionValidator::OptimizedMotionValidator(const ompl::base::SpaceInformationPtr& si,
                                                   std::shared_ptr<BatchSteer> steer, EdgeDirection direction)
    : ompl::base::MotionValidator(si), steer_(std::move(steer)), direction_(direction) {
  checkedSpace(si, steer_, "OptimizedMotionValidator");
}

bool OptimizedMotionValidator::acceptsPoses(const Pose& a, const Pose& b) const {
  // Equal poses: the motion is the state itself, whose validity the caller checks.
  if (sameDubinsPose(a, b, steer_->car().rho)) return true;
  if (direction_ == EdgeDirection::kAsAsked) return steerPoses(*steer_, a, b).cert.certified;
  const std::vector<SteerEdge> both = steerBothWays(*steer_, a, b);
  return both[0].cert.certified && both[1].cert.certified;
}

bool OptimizedMotionValidator::checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const {
  checked_.fetch_add(1);
  const Pose a = DubinsCarSpace::pose(s1), b = DubinsCarSpace::pose(s2);
  // The state check first: it is cheap, and a solve for an invalid end state is wasted.
  const bool ok = finitePose(b) && si_->isValid(s2) && acceptsPoses(a, b);
  if (ok) accepted_.fetch_add(1);
  return ok;
}

bool OptimizedMotionValidator::lastValidOnEdge(const Pose& a, const Pose& b, Pose* last, double* fraction) const {
  if (!finitePose(a) || !finitePose(b) || sameDubinsPose(a, b, steer_->car().rho)) return false;
  const SteerEdge e = steerPoses(*steer_, a, b);
  const Trajectory& tr = e.trajectory();
  // Only a dynamically feasible trajectory has meaningful intermediate states.
  if (!e.cert.converged || !e.cert.boundsMet || tr.states.size() < 3) return false;
  const int n = tr.intervals();
  const auto& space = *si_->getStateSpace()->as<ompl::base::SE2StateSpace>();
  ScratchState scratch(*si_);
  // Knots 1..k valid by the state checker (k < n: the end is what failed).
  std::vector<Pose> knots(n);
  int k = 0;
  for (int j = 1; j < n; ++j) {
    setSe2Pose(space, scratch.get(), tr.states[j]);
    if (!si_->isValid(scratch.get())) break;
    knots[j] = DubinsCarSpace::pose(scratch.get());  // heading wrapped as a planner stores it
    k = j;
  }
  // With a forest, the longest collision-free prefix 0..m (prefixes nest, so bisect).
  const BatchSteerConfig& cfg = steer_->config();
  if (cfg.forest != nullptr && k > 0) {
    auto prefixClear = [&](int m) {
      Trajectory p;
      p.speed = tr.speed;
      p.states.assign(tr.states.begin(), tr.states.begin() + m + 1);
      p.controls.assign(tr.controls.begin(), tr.controls.begin() + m + 1);
      p.times.assign(tr.times.begin(), tr.times.begin() + m + 1);
      try {
        return env::trajectoryClearance(*cfg.forest, p, cfg.margin, cfg.denseStep).collisionFree;
      } catch (const std::invalid_argument&) {
        return false;
      }
    };
    int lo = 0, hi = k;  // prefix lo is clear (a single point: the valid start); find the largest
    while (lo < hi) {
      const int mid = (lo + hi + 1) / 2;
      if (prefixClear(mid))
        lo = mid;
      else
        hi = mid - 1;
    }
    k = lo;
  }
  // The prefix is a hint only: the motion a -> knot is steered anew and must pass as a
  // motion of its own, so whatever a planner adds with lastValid is certified.
  for (int m = k, tries = 0; m >= 1 && tries < 3; m /= 2, ++tries) {
    if (!acceptsPoses(a, knots[m])) continue;
    *last = knots[m];
    *fraction = tr.times[m] / tr.times.back();
    return true;
  }
  return false;
}

bool OptimizedMotionValidator::checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                                           std::pair<ompl::base::State*, double>& lastValid) const {
  const Pose a = DubinsCarSpace::pose(s1), b = DubinsCarSpace::pose(s2);  // lastValid.first may be s2
  if (checkMotion(s1, s2)) return true;
  Pose last = a;
  double fraction = 0.0;
  lastValidOnEdge(a, b, &last, &fraction);
  if (lastValid.first != nullptr)
    setSe2Pose(*si_->getStateSpace()->as<ompl::base::SE2StateSpace>(), lastValid.first, last);
  lastValid.second = fraction;
  return false;
}

// ---- OptimizedCostObjective ------------------------------------------------------------------

OptimizedCostObjective::OptimizedCostObjective(const ompl::base::SpaceInformationPtr& si,
                                               std::shared_ptr<BatchSteer> steer, EdgeDirection direction)
    : ompl::base::OptimizationObjective(si), steer_(std::move(steer)), direction_(direction) {
  checkedSpace(si, steer_, "OptimizedCostObjective");
  description_ = direction_ == EdgeDirection::kBoth ? "Optimized edge cost (gputrajopt, both directions)"
                                                    : "Optimized edge cost (gputrajopt)";
}

ompl::base::Cost OptimizedCostObjective::stateCost(const ompl::base::State*) const { return identityCost(); }

ompl::base::Cost OptimizedCostObjective::motionCost(const ompl::base::State* s1, const ompl::base::State* s2) const {
  const Pose a = DubinsCarSpace::pose(s1), b = DubinsCarSpace::pose(s2);
  if (sameDubinsPose(a, b, steer_->car().rho)) return identityCost();
  if (direction_ == EdgeDirection::kAsAsked) {
    const SteerEdge e = steerPoses(*steer_, a, b);
    return e.cert.certified ? ompl::base::Cost(e.result.cost) : infiniteCost();
  }
  const std::vector<SteerEdge> both = steerBothWays(*steer_, a, b);
  if (!both[0].cert.certified || !both[1].cert.certified) return infiniteCost();
  return ompl::base::Cost(std::max(both[0].result.cost, both[1].result.cost));
}

ompl::base::Cost OptimizedCostObjective::motionCostHeuristic(const ompl::base::State* s1,
                                                             const ompl::base::State* s2) const {
  const Pose a = DubinsCarSpace::pose(s1), b = DubinsCarSpace::pose(s2);
  if (sameDubinsPose(a, b, steer_->car().rho)) return identityCost();
  const DubinsPath<double> p = analyticDubinsPath(a, b, steer_->car().rho);
  return p.valid ? ompl::base::Cost(p.length()) : identityCost();  // 0 bounds anything from below
}

}  // namespace gto::steer
