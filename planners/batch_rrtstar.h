/// @file
/// BatchRRTstar: an RRT* for the forward-only Dubins car that grows its tree a batch of samples
/// at a time, with parent choice, goal connections and rewiring each sent as one BatchSteer
/// call, and optimized, certified edges.
///
/// Follows RRT* (S. Karaman, E. Frazzoli, "Sampling-based algorithms for optimal motion
/// planning", IJRR 30(7), 2011; k-nearest variant), with the extension step batched. Each
/// round:
/// 1. draws batch_size samples (the goal state with probability goal_bias); each is extended
///    from its nearest tree node by the analytic Dubins length (the car's lower bound), along
///    the analytic path and at most range metres, to a tentative node x, kept if valid;
/// 2. the tentative nodes' near sets, the k nodes u of the tree as it stood at the start of
///    the round with the smallest Dubins length u -> x (k = k_factor * e (1 + 1/d) log(n),
///    n the tree's size, d = 3), plus x's nearest node, give the parent edges u -> x;
///    with the goal connections (x -> goal for x within range of the goal, and the nearest
///    node -> goal for a goal sample within range) they are solved in ONE steer() call, and
///    each x takes the parent of least cost-to-come over its certified edges (x is dropped
///    when none is certified);
/// 3. the rewiring edges x -> u to the k nearest nodes by the Dubins length x -> u (the new
///    nodes of the round included) that could lower u's cost-to-come by the lower bound
///    (cost(x) + heuristic_factor * Dubins(x, u) < cost(u)) are solved in ONE steer() call;
///    certified ones that lower a cost are applied until none does, each propagating the new
///    costs to u's descendants.
/// Edges run parent -> child in the direction the car drives. The best solution is the least
/// cost-to-come plus goal edge over the goal connections; costs only decrease, so it never
/// gets worse. Rewiring keeps the tree acyclic: an ancestor of x has cost at most cost(x)
/// (edge costs are positive and added in floating point, which is monotone), so
/// cost(x) + c < cost(u) cannot hold for an ancestor u of x.
///
/// heuristic_factor (default 0.99) scales the Dubins lower bound for the transcription's
/// discretization error, as in BatchPRMstar (see batch_prm.h). As there, every edge the tree
/// takes is also checked at its dense states (path_step apart) against the SpaceInformation's
/// bounds and validity checker, and the solution path is the optimized trajectories' dense
/// states with its cost the sum of optimized edge costs [m].
///
/// The termination condition is checked between samples and rounds; a round's two batches,
/// once sent, are not interrupted (batch_size bounds them). solve() continues the tree of an
/// earlier call with the same goal state (a different goal starts over); clear() forgets it.
/// Parameter setters throw std::invalid_argument for a value outside the range stated
/// (params().setParam() returns false with an OMPL warning instead).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include <ompl/base/Planner.h>
#include <ompl/base/StateSampler.h>
#include <ompl/util/RandomNumbers.h>

#include "gto/steer/batch_steer.h"
#include "planners/planner_common.h"

namespace gto::planners {

/// What one round of BatchRRTstar did.
struct RrtRound {
  std::size_t tentative = 0;     ///< valid extensions proposed
  std::size_t added = 0;         ///< of those, added to the tree (a certified parent edge)
  std::size_t parentEdges = 0;   ///< edges of the first batch (parents and goal connections)
  std::size_t rewireEdges = 0;   ///< edges of the second batch
  std::size_t rewired = 0;       ///< parent changes made
  std::size_t nodes = 0;         ///< tree nodes after the round
  /// Edges certified by BatchSteer that the tree would have taken (parent, rewire or goal
  /// connection) but whose dense states failed the SpaceInformation's check.
  std::size_t denseRejected = 0;
  double bestCost = std::numeric_limits<double>::infinity();  ///< best solution cost after the round [m]
};

/// Batched RRT* with optimized, certified, directed edges (see the file comment).
class BatchRRTstar : public ompl::base::Planner {
 public:
  /// Planner for si, whose space must be a DubinsCarSpace with steer's car; throws
  /// ompl::Exception for a null steer, another state space, another car or a cost other
  /// than path length.
  BatchRRTstar(const ompl::base::SpaceInformationPtr& si, std::shared_ptr<steer::BatchSteer> steer);
  /// Frees the tree's states.
  ~BatchRRTstar() override;

  /// Grows the tree in rounds until ptc (or the objective's cost threshold is met).
  /// EXACT_SOLUTION once a goal connection exists, else TIMEOUT; INVALID_START,
  /// INVALID_GOAL, UNRECOGNIZED_GOAL_TYPE or ABORT with an OMPL_ERROR saying why.
  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
  /// Forgets the tree, the goal connections and the round history (not the parameters).
  void clear() override;
  /// Allocates the sampler; a range of 0 becomes 0.2 times the space's maximum extent.
  void setup() override;
  /// Tree nodes (roots as start vertices), the goal vertex, the tree's edges parent -> child
  /// and the goal connections node -> goal, with their optimized costs [m].
  void getPlannerData(ompl::base::PlannerData& data) const override;

  /// Samples per round (>= 1).
  void setBatchSize(unsigned n);
  /// Samples per round.
  unsigned getBatchSize() const { return batchSize_; }
  /// Longest extension by the Dubins length [m] (>= 0; 0: set by setup()).
  void setRange(double metres);
  /// Longest extension [m].
  double getRange() const { return range_; }
  /// Probability of sampling the goal state, in [0, 1].
  void setGoalBias(double p);
  /// Probability of sampling the goal state.
  double getGoalBias() const { return goalBias_; }
  /// Multiplier of k_RRT* = e (1 + 1/d) in k (> 0; 1 is RRT*'s rule).
  void setKFactor(double f);
  /// Multiplier of k_RRT*.
  double getKFactor() const { return kFactor_; }
  /// Scale of the Dubins lower bound in the rewiring test, in [0, 1).
  void setHeuristicFactor(double f);
  /// Scale of the Dubins lower bound in the rewiring test.
  double getHeuristicFactor() const { return heuristicFactor_; }
  /// Spacing of the solution path's dense states [m] (> 0; default rho / 10).
  void setPathStep(double metres);
  /// Spacing of the solution path's dense states [m].
  double getPathStep() const { return pathStep_; }

  /// The rounds so far, oldest first.
  const std::vector<RrtRound>& rounds() const { return rounds_; }
  /// Cost of the best solution so far [m]; infinity without one. Safe from any thread.
  double bestCost() const { return bestCost_.load(); }
  /// The best path's optimized trajectories, edge by edge from the start (each with its own
  /// times from 0); empty without a path. Safe from any thread.
  std::vector<Trajectory> bestTrajectories() const { return bestEdges_.get(); }
  /// The steering entry point.
  const std::shared_ptr<steer::BatchSteer>& batchSteer() const { return steer_; }

 private:
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);

  /// A tree node and the edge from its parent.
  struct Node {
    ompl::base::State* state = nullptr;
    std::size_t parent = kNone;  ///< kNone for a root (start state)
    double edgeCost = 0;         ///< optimized cost of parent -> this [m]
    double cost = 0;             ///< cost-to-come [m]
    std::shared_ptr<const Trajectory> trajectory;  ///< parent -> this
    std::vector<std::size_t> children;
  };
  /// A certified edge node -> goal.
  struct GoalLink {
    std::size_t node = 0;
    double cost = 0;
    std::shared_ptr<const Trajectory> trajectory;
  };
  /// A certified rewiring edge from -> to.
  struct Rewire {
    std::size_t from = 0, to = 0;
    double cost = 0;
    std::shared_ptr<const Trajectory> trajectory;
    std::uint8_t denseCheck = 0;  ///< 0 not yet, 1 valid, 2 invalid
  };

  /// Adds a node (takes state); its id.
  std::size_t addNode(ompl::base::State* state, std::size_t parent, double edgeCost,
                      std::shared_ptr<const Trajectory> trajectory);
  /// One round (see the file comment). False if ptc stopped it while sampling.
  bool runRound(const ompl::base::PlannerTerminationCondition& ptc);
  /// Makes from the parent of to, and updates the costs of to's subtree.
  void reparent(std::size_t to, std::size_t from, double edgeCost, std::shared_ptr<const Trajectory> trajectory);
  /// Dense states of a certified edge valid in si; counts a failure in denseRejected_.
  bool denseValid(const Trajectory& trajectory);
  /// Reports the best goal connection if it beats the best solution so far.
  void updateBestSolution();
  /// Frees the tree.
  void freeTree();
  /// A range of 0 becomes 0.2 times the space's maximum extent (ompl::tools::SelfConfig).
  void configureRange();

  std::shared_ptr<steer::BatchSteer> steer_;
  const steer::DubinsCarSpace* space_ = nullptr;
  ompl::base::StateSamplerPtr sampler_;
  ompl::RNG rng_;
  ompl::base::OptimizationObjectivePtr opt_;

  unsigned batchSize_ = 64;
  double range_ = 0;
  double goalBias_ = 0.05;
  double kFactor_ = 1.0;
  double heuristicFactor_ = 0.99;
  double pathStep_ = 0.1;

  std::vector<Node> nodes_;
  std::size_t rootCount_ = 0;
  ompl::base::State* goal_ = nullptr;  ///< copy of the goal state (null before the first solve)
  std::vector<GoalLink> goalLinks_;
  std::vector<char> goalTried_;       ///< per node: node -> goal already sent
  detail::DubinsNeighbors neighbors_;  ///< the tree's nodes, by node id
  std::vector<RrtRound> rounds_;
  std::size_t denseRejected_ = 0;     ///< counter for the round in progress
  std::atomic<double> bestCost_{std::numeric_limits<double>::infinity()};
  detail::BestEdges bestEdges_;  ///< the best path's edges
  std::atomic<std::uint64_t> roundCount_{0}, edgesSolved_{0}, nodeCount_{0};
};

}  // namespace gto::planners
