/// @file
/// BatchSteer: the one entry point of the steering layer. It takes (start, goal) pose pairs,
/// solves the ones it has not seen in one call of the chosen backend (CUDA, CpuParallel,
/// CpuSerial), and returns per edge the solver's result and a certificate: an edge is usable
/// only if it is certified (converged, defects and turn-rate bound within the tolerances
/// below, and collision-free by env::trajectoryClearance, densely along the spline).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include <ompl/base/SpaceInformation.h>
#include <ompl/geometric/PathGeometric.h>

#include "gto/colloc/backend.h"
#include "gto/colloc/edge.h"
#include "gto/env/clearance_batch.h"
#include "gto/env/forest.h"
#include "gto/span.h"
#include "gto/steer/dubins_space.h"

namespace gto::steer {

/// One edge to steer: from start to goal, forward only.
struct PosePair {
  Pose start{};  ///< (x [m], y [m], heading [rad])
  Pose goal{};   ///< (x [m], y [m], heading [rad])
};

/// Why an edge may or may not be used. All three checks must pass for certified.
struct Certificate {
  bool converged = false;      ///< the solver's status is kConverged
  /// The trajectory meets its constraints: maxDefect <= defectTol and maxBoundViolation <=
  /// boundTol (BatchSteer::defectTol(), boundTol()); false without knots or when not finite.
  bool boundsMet = false;
  /// Certified dense clearance >= margin along the whole spline (env::trajectoryClearance's
  /// bound, computed by the checker of the solving backend: on the GPU for CUDA); true
  /// without a forest; false when not converged (nothing worth checking).
  bool collisionFree = false;
  bool certified = false;          ///< converged && boundsMet && collisionFree
  double maxDefect = 0;            ///< the solver's largest |defect| (m, rad); NaN without knots
  double maxBoundViolation = 0;    ///< the solver's largest turn-rate bound violation [rad/s]; NaN without knots
  /// Certified lower bound on the clearance along the spline [m]; +infinity without a
  /// forest, NaN when not checked (not converged).
  double minClearance = 0;
};

/// The answer for one edge.
struct SteerEdge {
  EdgeResult result;  ///< status, cost, final time, defects, knots (colloc/edge.h)
  Certificate cert;   ///< whether the edge may be used
  /// The optimized trajectory (knots; evaluate with stateAt); empty unless solved.
  const Trajectory& trajectory() const { return result.trajectory; }
};

/// How BatchSteer is set up. Not changeable afterwards: the cache depends on all of it.
struct BatchSteerConfig {
  /// "auto" (CUDA when built and a GPU is usable, else CpuParallel, saying why in one log
  /// line), "cuda", "parallel" or "serial".
  std::string backend = "auto";
  unsigned threads = 0;  ///< CpuParallel's threads (0: all cores)
  SolveOptions solve;    ///< the collocation solver's options (intervals, starts, tolerances)
  DubinsCar car;         ///< speed and turning radius of the car every edge uses
  /// Obstacles for the certificate; not owned, must outlive the BatchSteer. nullptr: no
  /// obstacles (every converged edge within tolerances is certified).
  const env::Forest2D* forest = nullptr;
  double margin = 0.0;      ///< required clearance [m], >= 0
  double denseStep = 0.0;   ///< trajectoryClearance's maxStep [m] (0: env::kDefaultClearanceStep)
  bool cache = true;        ///< remember results by the exact pair (bit patterns)
  std::size_t cacheCapacity = 1u << 20;  ///< entries kept; when full, the cache starts over
  /// Largest maxDefect accepted (m, rad); 0: 10 * max(1, rho) * the solver's primal
  /// tolerance (at least kFloatTolFloor in float), whose defects are normalized by rho.
  double defectTol = 0.0;
  /// Largest maxBoundViolation accepted [rad/s]; 0: 10 * (speed / rho) * the same tolerance.
  double boundTol = 0.0;
};

/// What BatchSteer has done since construction (or resetStats()).
struct SteerStats {
  std::uint64_t calls = 0;       ///< steer() calls
  std::uint64_t edges = 0;       ///< edges asked for
  std::uint64_t solved = 0;      ///< edges sent to the backend
  std::uint64_t cacheHits = 0;   ///< edges answered from the cache (or a repeat in the same call)
  std::uint64_t badInput = 0;    ///< edges rejected before the backend (kBadInput)
  std::uint64_t certified = 0;   ///< edges returned certified (hits included)
  double solveSeconds = 0;       ///< wall time in the backend
  double checkSeconds = 0;       ///< wall time in the certificates' clearance checks
  /// Of checkSeconds, the checker's time on its device (upload, kernel, download; CUDA
  /// events); 0 when the checks run on the host.
  double checkDeviceSeconds = 0;
};

/// Solves Dubins edges in batches and certifies them. Thread-safe: steer() may be called
/// from several threads (OMPL's PRM grows its roadmap in a second thread); the cache is
/// locked only for look-ups and inserts, never during a solve, and CpuParallel and CUDA
/// backends take concurrent batches in turns. Two threads missing on the same pair at once
/// both solve it (same result); a repeat within one call is solved once.
class BatchSteer {
 public:
  /// Picks the backend and checks the configuration. Throws std::invalid_argument for a
  /// bad configuration or backend name ("cuda" in a build without CUDA included), and
  /// gto::CudaUnavailable for "cuda" without a usable GPU.
  explicit BatchSteer(BatchSteerConfig config);
  /// Releases the backend.
  ~BatchSteer();
  /// Not copyable: owns a backend and a cache.
  BatchSteer(const BatchSteer&) = delete;
  /// Not copyable: owns a backend and a cache.
  BatchSteer& operator=(const BatchSteer&) = delete;

  /// Results for every pair, in order, from one backend call for the pairs not cached.
  /// A bad pair (non-finite pose, start equal to goal, ...) gets kBadInput and a message
  /// and leaves the others alone; only batch-wide backend failures (e.g. a CUDA error) throw.
  std::vector<SteerEdge> steer(Span<const PosePair> pairs);
  /// One pair: steer() of a batch of one.
  SteerEdge steerOne(const Pose& start, const Pose& goal);
  /// Pays the backend's one-time costs before planning: steers `edges` distinct short
  /// edges (loading the GPU kernels, sizing the buffers for batches of about that many),
  /// then empties the cache and zeroes the counters, so that the first planner round does
  /// not pay those costs.
  void warmUp(std::size_t edges = 1024);
  /// The certificate of a result under this configuration (tolerances, forest, margin).
  Certificate certify(const EdgeResult& result) const;

  /// Name of the backend in use: "cuda", "parallel" or "serial".
  const char* backendName() const { return backend_->name(); }
  /// Where the dense clearance checks run: the solving backend's name, or "none" without a
  /// forest.
  const char* clearanceName() const { return clearance_ ? clearance_->name() : "none"; }
  /// Why that backend: for "auto", what was tried; otherwise "requested".
  const std::string& backendNote() const { return note_; }
  /// The configuration (with the tolerances as given, 0 meaning default).
  const BatchSteerConfig& config() const { return config_; }
  /// The car.
  const DubinsCar& car() const { return config_.car; }
  /// The maxDefect tolerance in effect (m, rad).
  double defectTol() const { return defectTol_; }
  /// The maxBoundViolation tolerance in effect [rad/s].
  double boundTol() const { return boundTol_; }

  /// Counters so far.
  SteerStats stats() const;
  /// Zeroes the counters (the cache stays).
  void resetStats();
  /// Empties the cache (e.g. between benchmark runs).
  void clearCache();
  /// Number of cached edges.
  std::size_t cacheSize() const;

 private:
  /// The six doubles' bit patterns: -0 and 0, and NaNs, are told apart exactly.
  using Key = std::array<std::uint64_t, 6>;
  struct KeyHash {
    std::size_t operator()(const Key& k) const;
  };
  static Key keyOf(const PosePair& p);
  /// The certificate given the clearance check's outcome (null: not checked).
  Certificate certifyChecked(const EdgeResult& result, const env::BatchClearanceResult* check) const;

  BatchSteerConfig config_;
  std::unique_ptr<SteerBackend> backend_;
  std::unique_ptr<env::BatchClearance> clearance_;  ///< on the backend's device; null without a forest
  std::string note_;
  double defectTol_ = 0, boundTol_ = 0;
  mutable std::mutex mutex_;  ///< guards cache_ and stats_
  std::unordered_map<Key, SteerEdge, KeyHash> cache_;
  SteerStats stats_;
  double checkDeviceBase_ = 0;  ///< clearance_->deviceSeconds() at the last resetStats()
};

/// Dense states of a trajectory at times 0, dt, 2 dt, ..., t_f (t_f always included), as
/// SE(2) states of si's space (which must be an SE2StateSpace). Throws std::invalid_argument
/// for an empty trajectory, dt not positive and finite, more than 10^7 states, or another space.
ompl::geometric::PathGeometric toPathGeometric(const ompl::base::SpaceInformationPtr& si,
                                               const Trajectory& trajectory, double dt);
/// count >= 2 states at equal times from 0 to t_f; same checks (a separate name, since an
/// integer count would otherwise convert to a time step as readily).
ompl::geometric::PathGeometric toPathGeometricByCount(const ompl::base::SpaceInformationPtr& si,
                                                      const Trajectory& trajectory, std::size_t count);

}  // namespace gto::steer
