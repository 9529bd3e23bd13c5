/// @file
/// BatchPRMstar: a PRM*-style roadmap planner for the forward-only Dubins car whose edges are
/// optimized trajectories, solved a whole round at a time in one BatchSteer call.
///
/// Follows PRM* (S. Karaman, E. Frazzoli, "Sampling-based algorithms for optimal motion
/// planning", IJRR 30(7), 2011), grown in batches of samples as in batch-sampling planners:
/// round r samples n_r = initial_samples * growth_factor^r new valid states (at most
/// max_round_samples); each new state proposes directed edges to its k nearest vertices by the
/// analytic Dubins length (new -> old) and from its k nearest (old -> new), k = k_factor *
/// e (1 + 1/d) log(n) with n the roadmap's size and d = 3; both directions are candidates,
/// each ranked by its own lower bound. All the round's candidates go to BatchSteer in one
/// steer() call; the certified ones (converged, within tolerances, collision-free densely along
/// the spline) become directed edges whose cost is the optimized length [m]. A* then searches
/// the roadmap from the start states to the goal state, and the best path so far is kept:
/// the roadmap only grows, so the best cost never increases from round to round.
///
/// Candidates are exact k-nearest by the Dubins length (detail::DubinsNeighbors: a grid over
/// positions filters, since the Dubins length is not a metric), searched for the round's new
/// vertices on all cores at once. Edges into a start or out of the goal are never proposed:
/// no shortest path uses them.
///
/// The A* heuristic is heuristic_factor times the analytic Dubins length to the goal. The
/// Dubins length is the shortest path of the continuous car, and it obeys the triangle
/// inequality, so with edge costs at least heuristic_factor times their own Dubins length the
/// heuristic is admissible and consistent. An optimized edge is a discretized car path and
/// comes out below its Dubins length only by the transcription's error: on 2000 random pairs
/// at N = 16 (rho = 3 m), never, at least 1 + 3e-7 times it, so the default 0.99 leaves a wide
/// margin. The search also reopens vertices, so a larger error could cost optimality of one
/// search, never correctness of the path.
///
/// Each edge in a returned path is additionally checked at its dense states (those the
/// solution path shows, every path_step metres) against the SpaceInformation's bounds and
/// validity checker, lazily, only when A* puts it on a path: BatchSteer's certificate knows
/// only its own forest, while OMPL checks paths with the SpaceInformation.
///
/// The solution is exact (it ends at the goal state) and is reported as a PathGeometric of
/// the optimized trajectories' dense states (path_step apart), with the vertices written
/// exactly at the joints; its cost is the sum of the optimized edge costs [m] in a path-length
/// objective (detail::pathLengthObjective), set on the PlannerSolution so that the problem
/// definition ranks solutions by it. solve() continues the roadmap of an earlier call
/// with the same goal state (a different goal starts over); clear() forgets it.
///
/// The termination condition is checked between rounds and while sampling; a round's batch,
/// once sent, is not interrupted, so solve() may overrun by up to one round's steering time
/// (bounded through max_round_samples). The defaults (25 samples, doubling, at most 4096 a
/// round) are for a first path soon and the best cost at 50 ms on the CUDA backend
/// (docs/benchmarks.md: on the default forest, 25 reached 128.7 m by 46 ms, 100 reached
/// 140.9 m by 79 ms); a forest whose first path needs more samples costs a few small rounds.
/// On the CPU (~0.3-0.4 ms an edge at N = 16 on one core) a smaller max_round_samples keeps
/// rounds short.
///
/// Parameter setters throw std::invalid_argument for a value outside the range stated;
/// through params().setParam() (and so Benchmark configurations) that is a false return with
/// an OMPL warning, the old value kept.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include <ompl/base/Planner.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/ValidStateSampler.h>
#include <ompl/util/RandomNumbers.h>

#include "gto/steer/batch_steer.h"
#include "planners/planner_common.h"

namespace gto::planners {

/// What one round of BatchPRMstar did.
struct PrmRound {
  std::size_t samples = 0;         ///< new states sampled this round
  std::size_t vertices = 0;        ///< roadmap vertices after the round
  bool informed = false;           ///< samples drawn from the informed set of the best cost before the round
  std::size_t pathSamples = 0;     ///< of the samples, those drawn near the best path
  std::size_t pruned = 0;          ///< candidate edges left out by the informed bound
  std::size_t candidateEdges = 0;  ///< directed edges sent to BatchSteer (one steer() call)
  std::size_t certifiedEdges = 0;  ///< of those, certified and added
  std::size_t edges = 0;           ///< roadmap edges after the round
  /// Edges certified by BatchSteer that A* put on a path but whose dense states failed the
  /// SpaceInformation's check (dropped) during this round's search.
  std::size_t denseRejected = 0;
  double bestCost = std::numeric_limits<double>::infinity();  ///< best path cost after the round [m]
  double steerSeconds = 0;         ///< wall time of the round's steer() call [s]
  /// Of that, BatchSteer's time in the backend and in the clearance checks [s] (from its
  /// counters: exact when no other planner shares the BatchSteer at the same time).
  double solveSeconds = 0, checkSeconds = 0;
  double checkDeviceSeconds = 0;   ///< of checkSeconds, on the checker's device (0 on the host) [s]
  double sampleSeconds = 0;        ///< wall time of the sampling [s]
  double searchSeconds = 0;        ///< wall time of the search and the dense checks of its edges [s]
  double seconds = 0;              ///< wall time of the whole round: sampling, candidates, steering, search [s]
};

/// Batch PRM* with optimized, certified, directed edges (see the file comment).
class BatchPRMstar : public ompl::base::Planner {
 public:
  /// Planner for si, whose space must be a DubinsCarSpace with steer's car; edges are
  /// steered by steer (shared, e.g. with a demo's statistics). Throws ompl::Exception for a
  /// null steer, another state space, another car or a cost other than path length.
  BatchPRMstar(const ompl::base::SpaceInformationPtr& si, std::shared_ptr<steer::BatchSteer> steer);
  /// Frees the roadmap's states.
  ~BatchPRMstar() override;

  /// Grows the roadmap in rounds until ptc (or the objective's cost threshold is met).
  /// EXACT_SOLUTION once a path exists, else TIMEOUT; INVALID_START, INVALID_GOAL,
  /// UNRECOGNIZED_GOAL_TYPE (goal not a GoalState) or ABORT (no problem definition) with an
  /// OMPL_ERROR saying why.
  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
  /// Forgets the roadmap, the best path and the round history (not the parameters).
  void clear() override;
  /// Allocates the state sampler.
  void setup() override;
  /// Vertices (start vertices and the goal tagged as such) and the certified directed edges
  /// with their optimized costs [m].
  void getPlannerData(ompl::base::PlannerData& data) const override;

  /// States sampled in round 0 (>= 1).
  void setInitialSamples(unsigned n);
  /// States sampled in round 0.
  unsigned getInitialSamples() const { return initialSamples_; }
  /// Factor from one round's samples to the next's (>= 1; 2 doubles them).
  void setGrowthFactor(double f);
  /// Factor from one round's samples to the next's.
  double getGrowthFactor() const { return growthFactor_; }
  /// Cap on one round's samples (>= 1): bounds a round's batch and so solve()'s overrun.
  void setMaxRoundSamples(unsigned n);
  /// Cap on one round's samples.
  unsigned getMaxRoundSamples() const { return maxRoundSamples_; }
  /// Multiplier of k_PRM* = e (1 + 1/d) in k (> 0; 1 is PRM*'s rule).
  void setKFactor(double f);
  /// Multiplier of k_PRM*.
  double getKFactor() const { return kFactor_; }
  /// A*'s heuristic: this times the analytic Dubins length to the goal (0: Dijkstra; < 1).
  void setHeuristicFactor(double f);
  /// A*'s heuristic factor.
  double getHeuristicFactor() const { return heuristicFactor_; }
  /// Once a path of cost c exists, sample only the informed set of c (detail::InformedSampler:
  /// states through which a path can beat c by the Dubins bound) and propose only candidate
  /// edges u -> v whose bound heuristic_factor * (D(start, u) + D(u, v) + D(v, goal)) < c.
  /// Default true; off with heuristic_factor 0, which assumes nothing of the edge costs.
  void setInformed(bool on) { informed_ = on; }
  /// Whether sampling and candidates are informed once a path exists.
  bool getInformed() const { return informed_; }
  /// Share of a round's samples drawn near the best path, once one exists (in [0, 1); default
  /// 0.5): a point of the path (uniform along it) moved by a normal offset of rho / 2 in
  /// position and 0.3 rad in heading, kept only inside the informed set (when informed) and if
  /// valid. It refines the path's homotopy class fast; the other samples keep the roadmap
  /// dense everywhere a better path could be, so asymptotic optimality is PRM*'s.
  void setPathBias(double share);
  /// Share of samples drawn near the best path.
  double getPathBias() const { return pathBias_; }
  /// Spacing of the solution path's dense states [m] (> 0; default rho / 10).
  void setPathStep(double metres);
  /// Spacing of the solution path's dense states [m].
  double getPathStep() const { return pathStep_; }

  /// The rounds so far, oldest first.
  const std::vector<PrmRound>& rounds() const { return rounds_; }
  /// Cost of the best path so far [m]; infinity without one. Safe from any thread.
  double bestCost() const { return bestCost_.load(); }
  /// The best path's optimized trajectories, edge by edge from the start (each with its own
  /// times from 0); empty without a path. Safe from any thread.
  std::vector<Trajectory> bestTrajectories() const { return bestEdges_.get(); }
  /// The steering entry point.
  const std::shared_ptr<steer::BatchSteer>& batchSteer() const { return steer_; }

 private:
  /// A certified directed edge.
  struct Edge {
    std::size_t to = 0;               ///< head vertex
    double cost = 0;                  ///< optimized length [m]
    std::shared_ptr<const Trajectory> trajectory;  ///< the optimized trajectory
    /// Dense states checked against si: 0 not yet, 1 valid, 2 invalid (edge unusable).
    std::uint8_t denseCheck = 0;
  };
  /// Where an edge is stored: out_[from][index].
  struct EdgeRef {
    std::size_t from = 0;
    std::size_t index = 0;
  };

  /// Adds a vertex (copies state); its id.
  std::size_t addVertex(const ompl::base::State* state);
  /// One round: sample, propose, steer, add, search. False if ptc stopped it while sampling
  /// (nothing is added then).
  bool runRound(const ompl::base::PlannerTerminationCondition& ptc);
  /// A* from the starts to the goal; its path's edges are then checked densely against si
  /// (once each), and the search repeats without any that fail. False if no path.
  bool searchBestPath(std::vector<EdgeRef>* path, double* cost);
  /// A* over the edges not found invalid: the edges of a cheapest path and its cost.
  bool astar(std::vector<EdgeRef>* path, double* cost) const;
  /// Builds and reports the path.
  void reportPath(const std::vector<EdgeRef>& path, double cost);
  /// Frees the roadmap.
  void freeRoadmap();

  std::shared_ptr<steer::BatchSteer> steer_;
  const steer::DubinsCarSpace* space_ = nullptr;
  ompl::base::ValidStateSamplerPtr sampler_;
  ompl::base::OptimizationObjectivePtr opt_;

  unsigned initialSamples_ = 25;
  double growthFactor_ = 2.0;
  unsigned maxRoundSamples_ = 4096;
  double kFactor_ = 1.0;
  double heuristicFactor_ = 0.99;
  double pathStep_ = 0.1;
  bool informed_ = true;
  double pathBias_ = 0.5;
  std::vector<steer::Pose> pathPoses_;  ///< the best path's dense states, path_step apart
  ompl::RNG rng_;                       ///< for the path-biased samples

  std::vector<ompl::base::State*> states_;     ///< vertex states, by id
  std::vector<std::vector<Edge>> out_;         ///< out-edges, by tail id
  std::vector<std::size_t> startIds_;          ///< start vertices
  std::vector<std::size_t> pendingIds_;        ///< vertices whose candidate edges are still to be proposed
  std::unique_ptr<detail::InformedSampler> informedSampler_;  ///< for the current starts and goal
  std::vector<double> lbFrom_, lbTo_;          ///< informed bounds start -> v and v -> goal [m], by id
  std::size_t informedStarts_ = 0;             ///< starts the informed sampler was made for
  double informedFactor_ = 0;                  ///< and the heuristic factor its bounds use
  std::size_t goalId_ = 0;                     ///< goal vertex (valid when haveGoal_)
  bool haveGoal_ = false;
  detail::DubinsNeighbors neighbors_;
  std::size_t edgeCount_ = 0;
  std::vector<PrmRound> rounds_;
  std::size_t denseRejected_ = 0;              ///< counter for the round in progress
  std::atomic<double> bestCost_{std::numeric_limits<double>::infinity()};
  detail::BestEdges bestEdges_;  ///< the best path's edges
  std::atomic<std::uint64_t> roundCount_{0}, edgesSolved_{0}, vertexCount_{0};
};

}  // namespace gto::planners
