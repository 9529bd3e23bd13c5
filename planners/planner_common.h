/// @file
/// What BatchPRMstar and BatchRRTstar share: the checks of their inputs, the exact k-nearest
/// search by the analytic Dubins lower bound, the dense check of an edge against the
/// SpaceInformation, and the solution path built from optimized edge trajectories.
/// Internal to planners/ (namespace detail); not installed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/Planner.h>
#include <ompl/base/PlannerStatus.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/RandomNumbers.h>

#include "gto/colloc/edge.h"
#include "gto/parallel_for.h"
#include "gto/steer/batch_steer.h"
#include "gto/steer/dubins_space.h"

namespace gto::planners::detail {

/// k_PRM* = k_RRT* = e (1 + 1/d) for a d-dimensional space (Karaman & Frazzoli 2011): the
/// smallest constant for which k-nearest connection is asymptotically optimal.
double kNearestConstant(unsigned dimension);

/// ceil(factor * e (1 + 1/d) * log(n)), at least 1: the k of PRM* and k-nearest RRT*.
std::size_t kNearestCount(double factor, unsigned dimension, std::size_t n);

/// The DubinsCarSpace of si, after checking it against steer (same turning radius and speed,
/// path-length cost); throws ompl::Exception(planner, why) otherwise or if steer is null.
const steer::DubinsCarSpace& checkSpaceAndSteer(const std::string& planner, const ompl::base::SpaceInformationPtr& si,
                                                const steer::BatchSteer* steer);

/// Throws std::invalid_argument("<planner>: <name> must be <rule> (got <value>)"), for the
/// parameter setters; OMPL's ParamSet::setParam catches it and returns false with a warning.
[[noreturn]] void refuseParameter(const std::string& planner, const std::string& name, const std::string& rule,
                                  double value);

/// The start and goal of a problem, or why not: what both planners check before planning.
struct ProblemStates {
  ompl::base::PlannerStatus status{ompl::base::PlannerStatus::UNKNOWN};  ///< UNKNOWN when usable
  const ompl::base::State* goal = nullptr;  ///< the GoalState's state (owned by the goal)
};

/// Checks the problem definition: present, with a GoalState whose state is finite, in bounds
/// and valid by si's checker. Logs the reason with OMPL_ERROR and returns the status to give
/// (ABORT: no problem definition; INVALID_GOAL: no goal or a bad goal state;
/// UNRECOGNIZED_GOAL_TYPE: another kind of goal); status UNKNOWN means go ahead.
ProblemStates checkProblem(const std::string& planner, const ompl::base::SpaceInformationPtr& si,
                           const ompl::base::ProblemDefinitionPtr& pdef);

/// The objective solution costs are reported in: pdef's if it measures path length in metres
/// (a PathLengthOptimizationObjective or the adapter's OptimizedCostObjective), else a new
/// PathLengthOptimizationObjective (logged: these planners minimize path length only).
/// Sets pdef's objective when it has none, as OMPL's optimizing planners do.
ompl::base::OptimizationObjectivePtr pathLengthObjective(const std::string& planner,
                                                         const ompl::base::SpaceInformationPtr& si,
                                                         const ompl::base::ProblemDefinitionPtr& pdef);

/// A vertex found by DubinsNeighbors and its lower bound [m].
struct Neighbor {
  std::size_t id = 0;  ///< vertex id (order of add())
  double bound = 0;    ///< analytic Dubins length in the direction asked [m]
};

/// Exact k-nearest search by the analytic Dubins length, both directions, over a growing set
/// of poses. The Dubins length is neither symmetric nor a metric, so no metric tree can hold
/// it; but it is at least the Euclidean distance of the positions. So the poses sit in a
/// uniform grid of cells rho wide; the nearest cells (rings around the query's) give at least
/// 4k candidates, whose k-th Dubins length b bounds the k-th smallest; every vertex that can
/// beat it lies within Euclidean radius b, and those are ranked by their Dubins lengths.
/// nearest() only reads, so several threads may query at once (not while one adds).
class DubinsNeighbors {
 public:
  /// Search at turning radius rho [m] (> 0).
  explicit DubinsNeighbors(double rho);

  /// Forgets every pose.
  void clear();
  /// Adds a pose; its id is the number of poses added before it.
  std::size_t add(const steer::Pose& p);
  /// Number of poses.
  std::size_t size() const { return poses_.size(); }
  /// Pose of vertex id.
  const steer::Pose& pose(std::size_t id) const { return poses_[id]; }
  /// Analytic Dubins length a -> b [m] (the planners' lower bound on an optimized edge).
  double bound(const steer::Pose& a, const steer::Pose& b) const;

  /// The kOut vertices v with the smallest bound(q, v) into *out and the kIn with the smallest
  /// bound(v, q) into *in, each sorted by bound (ties by id); poses equal to q (sameDubinsPose)
  /// are left out, as no edge joins them. kOut = 0 or kIn = 0 skips that direction (out or in
  /// may then be null). Fewer are returned only when there are fewer vertices.
  void nearest(const steer::Pose& q, std::size_t kOut, std::size_t kIn, std::vector<Neighbor>* out,
               std::vector<Neighbor>* in) const;

 private:
  /// Cell of a coordinate.
  int cellOf(double v) const;
  /// Key of cell (i, j) in cells_.
  static std::uint64_t cellKey(int i, int j);
  /// Appends the ids of cell (i, j), if any, to ids.
  void appendCell(int i, int j, std::vector<std::size_t>* ids) const;

  double rho_, cell_;
  std::vector<steer::Pose> poses_;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells_;
  int iMin_ = 0, iMax_ = -1, jMin_ = 0, jMax_ = -1;  ///< occupied cells' range (empty: max < min)
};

/// Neighbour searches a thread takes at least in gto::parallelFor: one costs about what
/// starting a thread does, and a first round has only a few dozen.
constexpr std::size_t kMinSearchesPerThread = 8;

/// Uniform samples of the informed set of a cost c: the valid states x with
/// factor * (min over starts s of D(s, x) + D(x, g)) < c, D the analytic Dubins length. Any
/// state on a path cheaper than c lies in it when every edge costs at least factor times its
/// Dubins length (the same assumption as the planners' A* heuristic), so sampling only there
/// loses no better path (Gammell et al., "Informed RRT*", IROS 2014; "Batch Informed Trees",
/// ICRA 2015, with the Dubins length for the Euclidean one). Positions are drawn uniformly in
/// the Euclidean ellipses with the same foci and sum c / factor (Euclidean <= Dubins, so they
/// contain the set), or in the space's bounds when that is the smaller region; headings
/// uniformly; then rejected by the Dubins test and by si's bounds and validity checker. With
/// several starts an ellipse is chosen in proportion to its area and a point kept with
/// probability 1 / (the number of ellipses holding it), which keeps the union uniform.
class InformedSampler {
 public:
  /// Samples states of si (a DubinsCarSpace with 2-D bounds) for these start and goal poses;
  /// factor in (0, 1].
  InformedSampler(const ompl::base::SpaceInformationPtr& si, double rho, std::vector<steer::Pose> starts,
                  steer::Pose goal, double factor);
  /// Lower bound on the cost of any path through pose p: factor * (min_s D(s, p) + D(p, g)).
  double bound(const steer::Pose& p) const;
  /// Lower bound from the nearest start to p: factor * min_s D(s, p).
  double fromStart(const steer::Pose& p) const;
  /// Lower bound from p to the goal: factor * D(p, g).
  double toGoal(const steer::Pose& p) const;
  /// Writes a uniform sample of the informed set of cost c into state; false after maxTries
  /// rejected draws (the set may be empty, e.g. c below the bound of every state).
  bool sample(ompl::base::State* state, double c, std::size_t maxTries);
  /// Draws made and draws accepted so far (for the planners' statistics).
  std::size_t draws() const { return draws_; }
  /// Accepted samples so far.
  std::size_t accepted() const { return accepted_; }

 private:
  ompl::base::SpaceInformationPtr si_;
  const steer::DubinsCarSpace* space_;
  double rho_, factor_;
  std::vector<steer::Pose> starts_;
  steer::Pose goal_;
  double xmin_, xmax_, ymin_, ymax_;
  ompl::RNG rng_;
  std::size_t draws_ = 0, accepted_ = 0;
  /// One start's Euclidean ellipse for the cost last sampled: semi-axes, area (0: empty),
  /// centre and the direction of its major axis.
  struct Ellipse {
    double a = 0, b = 0, area = 0, cx = 0, cy = 0, cosA = 1, sinA = 0;
  };
  std::vector<Ellipse> ellipses_;
  double ellipseArea_ = 0;
  double ellipsesFor_ = std::numeric_limits<double>::quiet_NaN();  ///< the cost they are for
};

/// The times 0, dt, 2 dt, ..., t_f of a trajectory's dense states (t_f always included).
std::vector<double> denseTimes(const Trajectory& trajectory, double dt);

/// True if every dense state of the trajectory (denseTimes(dt)) is in si's bounds and valid
/// by si's checker: the edge's states as the solution path will show them. The end states
/// are the edge's vertices, checked when they were added, and are skipped.
bool denseStatesValid(const ompl::base::SpaceInformation& si, const steer::DubinsCarSpace& space,
                      const Trajectory& trajectory, double dt);

}  // namespace gto::planners::detail

namespace gto::planners {

/// The batch planners' solution path: the dense states of optimized trajectories. Consecutive
/// states are joined by the trajectory, not by the state space's interpolate() (the analytic
/// Dubins path between two states of a spline that turns a little tighter than rho between
/// knots is a 2 pi rho loop), so the PathGeometric answers would be wrong for it: length()
/// would add up such loops and check() would test them against the obstacles. While its
/// states are as the planner wrote them, length() is the trajectories' length (the sum of
/// speed * duration: the reported cost for the path-length objective) and check() checks
/// every state with the SpaceInformation (bounds and validity) and that no two consecutive
/// states are farther apart than the densification allows; once anything (e.g. OMPL's path
/// simplifier) has changed a state, both are PathGeometric's own.
class OptimizedPath : public ompl::geometric::PathGeometric {
 public:
  /// An empty path of si.
  explicit OptimizedPath(const ompl::base::SpaceInformationPtr& si) : ompl::geometric::PathGeometric(si) {}
  /// Marks the states written so far as the planner's: trajectory length [m] and the largest
  /// distance between consecutive states [m] that check() accepts.
  void seal(double trajectoryLength, double maxHop);
  /// The trajectories' length while sealed, else PathGeometric::length().
  double length() const override;
  /// Every state valid and within maxHop of the next while sealed, else PathGeometric::check().
  bool check() const override;
  /// True while the states are those seal() saw.
  bool sealed() const;

 private:
  std::vector<steer::Pose> snapshot_;
  double length_ = 0, maxHop_ = 0;
};

}  // namespace gto::planners

namespace gto::planners::detail {

/// The solution path through vertices[0], ..., vertices[n] along edges[i] (vertices[i] ->
/// vertices[i + 1]): each edge's optimized trajectory densified at time step dt
/// (steer::toPathGeometric), joints shared, and the vertices' states written exactly at the
/// joints (the solver's end knots equal them only up to rounding). One vertex and no edge
/// give a one-state path. The path is an OptimizedPath, sealed.
std::shared_ptr<ompl::geometric::PathGeometric> solutionPath(const ompl::base::SpaceInformationPtr& si,
                                                             const std::vector<const ompl::base::State*>& vertices,
                                                             const std::vector<const Trajectory*>& edges, double dt);

/// Adds path as an exact solution named planner with cost [m] in objective opt (so that the
/// problem definition ranks solutions by it), and reports it to pdef's intermediate-solution
/// callback if one is set.
void reportSolution(const ompl::base::Planner* planner, const ompl::base::ProblemDefinitionPtr& pdef,
                    const ompl::base::OptimizationObjectivePtr& opt,
                    const std::shared_ptr<ompl::geometric::PathGeometric>& path,
                    const std::vector<const ompl::base::State*>& vertices, double cost);

/// A directed pair of vertex ids as one key (ids below 2^32).
inline std::uint64_t edgeKey(std::size_t from, std::size_t to) {
  return (static_cast<std::uint64_t>(from) << 32) | static_cast<std::uint64_t>(to);
}

/// The best path's edges, start to goal, kept so that callers can read the exact optimized
/// trajectories (knots, turn rates, times) and not only the dense states. Thread-safe.
class BestEdges {
 public:
  /// Replaces the kept path.
  void set(std::vector<std::shared_ptr<const Trajectory>> edges);
  /// Copies of the kept trajectories; empty without a path.
  std::vector<Trajectory> get() const;
  /// Forgets the path.
  void clear();

 private:
  mutable std::mutex mutex_;
  std::vector<std::shared_ptr<const Trajectory>> edges_;
};

}  // namespace gto::planners::detail
