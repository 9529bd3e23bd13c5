// BatchSteer: backend choice, per-edge checks, the pair cache and the certificates.
#include "gto/steer/batch_steer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <utility>

#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/util/Console.h>

#include "gto/colloc/dubins_edge.h"
#include "gto/env/clearance.h"
#ifdef GTO_HAVE_CUDA_BACKEND
#include "cuda/cuda_backend.h"
#include "cuda/cuda_clearance.h"
#endif

namespace gto::steer {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

bool positiveFinite(double v) { return v > 0 && std::isfinite(v); }
bool nonNegativeFinite(double v) { return v >= 0 && std::isfinite(v); }

void checkConfig(const BatchSteerConfig& c) {
  if (!positiveFinite(c.car.speed)) throw std::invalid_argument("BatchSteer: car speed must be positive and finite");
  if (!positiveFinite(c.car.rho))
    throw std::invalid_argument("BatchSteer: car turning radius must be positive and finite");
  const DubinsCar cars[1] = {c.car};
  validateBatch(Span<const DubinsCar>(cars, 1), c.solve);  // throws std::invalid_argument
  if (!nonNegativeFinite(c.margin)) throw std::invalid_argument("BatchSteer: margin must be >= 0 and finite");
  if (!nonNegativeFinite(c.denseStep)) throw std::invalid_argument("BatchSteer: denseStep must be >= 0 and finite");
  if (!nonNegativeFinite(c.defectTol)) throw std::invalid_argument("BatchSteer: defectTol must be >= 0 and finite");
  if (!nonNegativeFinite(c.boundTol)) throw std::invalid_argument("BatchSteer: boundTol must be >= 0 and finite");
  if (c.cache && c.cacheCapacity == 0) throw std::invalid_argument("BatchSteer: cacheCapacity must be >= 1");
}

std::string cpuParallelDescription(const CpuParallelBackend& b) {
  return "CpuParallel (" + std::to_string(b.threads()) + " threads)";
}

/// The backend called name; *note says why it was chosen.
std::unique_ptr<SteerBackend> makeBackend(const std::string& name, unsigned threads, std::string* note) {
  if (name == "serial") {
    *note = "serial: requested";
    return std::make_unique<CpuSerialBackend>();
  }
  if (name == "parallel") {
    auto b = std::make_unique<CpuParallelBackend>(threads);
    *note = "parallel: requested, " + cpuParallelDescription(*b);
    return b;
  }
  if (name == "cuda") {
#ifdef GTO_HAVE_CUDA_BACKEND
    auto b = std::make_unique<CudaBackend>();  // throws CudaUnavailable without a usable GPU
    *note = "cuda: requested, " + b->deviceName();
    return b;
#else
    throw std::invalid_argument("BatchSteer: backend 'cuda' is not available: gputrajopt was built without CUDA "
                                "(available: serial, parallel, auto)");
#endif
  }
  if (name == "auto") {
    std::string why;
#ifdef GTO_HAVE_CUDA_BACKEND
    try {
      auto b = std::make_unique<CudaBackend>();
      *note = "auto: CUDA on " + b->deviceName();
      return b;
    } catch (const std::exception& e) {
      // CudaUnavailable (no GPU or driver) or a CUDA error while opening the device: either
      // way the GPU is not usable here, and the CPU gives the same results.
      why = std::string("no usable GPU (") + e.what() + ")";
    }
#else
    why = "built without CUDA";
#endif
    auto b = std::make_unique<CpuParallelBackend>(threads);
    *note = "auto: " + why + "; steering on " + cpuParallelDescription(*b);
    OMPL_INFORM("BatchSteer: %s", note->c_str());
    return b;
  }
  throw std::invalid_argument("BatchSteer: unknown backend '" + name + "' (use auto, cuda, parallel or serial)");
}

/// The SE(2) space of si, or std::invalid_argument.
const ompl::base::SE2StateSpace& se2Space(const ompl::base::SpaceInformationPtr& si) {
  const auto* space = si ? dynamic_cast<const ompl::base::SE2StateSpace*>(si->getStateSpace().get()) : nullptr;
  if (space == nullptr) throw std::invalid_argument("toPathGeometric: the space information's space is not SE(2)");
  return *space;
}

void checkTrajectory(const Trajectory& tr) {
  if (tr.states.size() < 2 || tr.times.size() != tr.states.size())
    throw std::invalid_argument("toPathGeometric: the trajectory needs at least two knots with times");
  if (!positiveFinite(tr.times.back())) throw std::invalid_argument("toPathGeometric: the final time is not positive");
}

ompl::geometric::PathGeometric pathAtTimes(const ompl::base::SpaceInformationPtr& si, const Trajectory& tr,
                                           const std::vector<double>& times) {
  const ompl::base::SE2StateSpace& space = se2Space(si);
  ompl::geometric::PathGeometric path(si);
  ompl::base::State* scratch = si->allocState();
  for (double t : times) {
    setSe2Pose(space, scratch, tr.stateAt(t));
    path.append(scratch);  // copies
  }
  si->freeState(scratch);
  return path;
}

constexpr std::size_t kMaxPathStates = 10000000;

}  // namespace

BatchSteer::BatchSteer(BatchSteerConfig config) : config_(std::move(config)) {
  checkConfig(config_);
  double tol = config_.solve.primalTol;
  if (config_.solve.precision == Precision::kFloat) tol = std::max(tol, kFloatTolFloor);
  defectTol_ = config_.defectTol > 0 ? config_.defectTol : 10.0 * std::max(1.0, config_.car.rho) * tol;
  boundTol_ = config_.boundTol > 0 ? config_.boundTol : 10.0 * config_.car.speed / config_.car.rho * tol;
  backend_ = makeBackend(config_.backend, config_.threads, &note_);
  if (config_.forest != nullptr) {
    const std::string b = backend_->name();
#ifdef GTO_HAVE_CUDA_BACKEND
    if (b == "cuda") clearance_ = std::make_unique<CudaClearance>(*config_.forest);
#endif
    if (!clearance_) clearance_ = env::makeCpuClearance(*config_.forest, b == "serial" ? 1u : config_.threads);
  }
}

BatchSteer::~BatchSteer() = default;

std::size_t BatchSteer::KeyHash::operator()(const Key& k) const {
  // splitmix64's finalizer over the six words: cheap and well mixed for nearby poses.
  std::uint64_t h = 0x9e3779b97f4a7c15ull;
  for (std::uint64_t w : k) {
    h ^= w + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ull;
    h = (h ^ (h >> 27)) * 0x94d049bb133111ebull;
    h ^= h >> 31;
  }
  return static_cast<std::size_t>(h);
}

BatchSteer::Key BatchSteer::keyOf(const PosePair& p) {
  Key k;
  const double v[6] = {p.start[0], p.start[1], p.start[2], p.goal[0], p.goal[1], p.goal[2]};
  static_assert(sizeof(double) == sizeof(std::uint64_t), "keys are the doubles' bit patterns");
  std::memcpy(k.data(), v, sizeof v);
  return k;
}

/// Worth a clearance check: converged with a spline (the others are never certified).
static bool needsCheck(const EdgeResult& r) { return r.status == EdgeStatus::kConverged && r.trajectory.states.size() >= 2; }

Certificate BatchSteer::certify(const EdgeResult& r) const {
  if (!clearance_ || !needsCheck(r)) return certifyChecked(r, nullptr);
  const Trajectory* t = &r.trajectory;
  const std::vector<env::BatchClearanceResult> check =
      clearance_->check(Span<const Trajectory* const>(&t, 1), config_.margin, config_.denseStep);
  return certifyChecked(r, &check.front());
}

Certificate BatchSteer::certifyChecked(const EdgeResult& r, const env::BatchClearanceResult* check) const {
  Certificate c;
  const bool haveTrajectory = r.trajectory.states.size() >= 2;
  c.converged = r.status == EdgeStatus::kConverged;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  c.maxDefect = haveTrajectory ? r.maxDefect : nan;
  c.maxBoundViolation = haveTrajectory ? r.maxBoundViolation : nan;
  // NaN compares false, so non-finite values fail here.
  c.boundsMet = haveTrajectory && c.maxDefect <= defectTol_ && c.maxBoundViolation <= boundTol_;
  if (!c.converged || !haveTrajectory) {
    c.collisionFree = false;
    c.minClearance = nan;
  } else if (config_.forest == nullptr) {
    c.collisionFree = true;
    c.minClearance = std::numeric_limits<double>::infinity();
  } else if (check == nullptr || !check->error.empty()) {
    // A trajectory the check rejects (non-finite knots) is not certifiable.
    c.collisionFree = false;
    c.minClearance = nan;
  } else {
    c.collisionFree = check->report.collisionFree;
    c.minClearance = check->report.minClearance;
  }
  c.certified = c.converged && c.boundsMet && c.collisionFree;
  return c;
}

std::vector<SteerEdge> BatchSteer::steer(Span<const PosePair> pairs) {
  const std::size_t n = pairs.size();
  std::vector<SteerEdge> out(n);
  const DubinsCar cars[1] = {config_.car};
  const Span<const DubinsCar> carTable(cars, 1);

  // 1. Per-edge checks, before anything reaches the backend or the cache.
  std::vector<char> bad(n, 0);
  std::uint64_t badCount = 0;
  for (std::size_t i = 0; i < n; ++i) {
    EdgeQuery q;
    q.start = pairs[i].start;
    q.goal = pairs[i].goal;
    std::string why = checkEdgeQuery(q, carTable);
    if (why.empty()) continue;
    bad[i] = 1;
    ++badCount;
    out[i].result.status = EdgeStatus::kBadInput;
    out[i].result.message = std::move(why);
    out[i].cert = certify(out[i].result);
  }

  // 2. Cache hits and repeats within this call; the rest is solved.
  std::vector<EdgeQuery> queries;
  std::vector<std::size_t> queryOf;                         // out index of each query
  std::vector<std::pair<std::size_t, std::size_t>> repeats;  // (out index, out index solved)
  std::vector<Key> keys;
  std::uint64_t hits = 0;
  {
    std::unique_lock<std::mutex> lock(mutex_, std::defer_lock);
    std::unordered_map<Key, std::size_t, KeyHash> firstInCall;
    if (config_.cache) lock.lock();
    for (std::size_t i = 0; i < n; ++i) {
      if (bad[i]) continue;
      if (config_.cache) {
        const Key k = keyOf(pairs[i]);
        const auto it = cache_.find(k);
        if (it != cache_.end()) {
          out[i] = it->second;
          ++hits;
          continue;
        }
        const auto first = firstInCall.emplace(k, i);
        if (!first.second) {
          repeats.emplace_back(i, first.first->second);
          ++hits;
          continue;
        }
        keys.push_back(k);
      }
      EdgeQuery q;
      q.start = pairs[i].start;
      q.goal = pairs[i].goal;
      queries.push_back(q);
      queryOf.push_back(i);
    }
  }

  // 3. One backend call for everything new, then the certificates.
  double solveSeconds = 0, checkSeconds = 0;
  if (!queries.empty()) {
    const Clock::time_point t0 = Clock::now();
    std::vector<EdgeResult> results = backend_->solve(queries, carTable, config_.solve);
    solveSeconds = secondsSince(t0);
    if (results.size() != queries.size())
      throw std::runtime_error(std::string("BatchSteer: backend '") + backend_->name() + "' returned " +
                               std::to_string(results.size()) + " results for " + std::to_string(queries.size()) +
                               " edges");
    const Clock::time_point t1 = Clock::now();
    // One batch of clearance checks on the backend's checker for every edge worth one.
    std::vector<const Trajectory*> toCheck;
    std::vector<std::size_t> checkOf(queries.size(), SIZE_MAX);
    if (clearance_) {
      for (std::size_t j = 0; j < queries.size(); ++j) {
        if (!needsCheck(results[j])) continue;
        checkOf[j] = toCheck.size();
        toCheck.push_back(&results[j].trajectory);
      }
    }
    const std::vector<env::BatchClearanceResult> checks =
        toCheck.empty() ? std::vector<env::BatchClearanceResult>{}
                        : clearance_->check(toCheck, config_.margin, config_.denseStep);
    for (std::size_t j = 0; j < queries.size(); ++j) {
      SteerEdge& e = out[queryOf[j]];
      e.cert = certifyChecked(results[j], checkOf[j] == SIZE_MAX ? nullptr : &checks[checkOf[j]]);
      e.result = std::move(results[j]);
    }
    checkSeconds = secondsSince(t1);
  }
  for (const auto& r : repeats) out[r.first] = out[r.second];

  std::uint64_t certified = 0;
  for (const SteerEdge& e : out) certified += e.cert.certified ? 1 : 0;

  // 4. Remember the new edges and count.
  std::lock_guard<std::mutex> lock(mutex_);
  if (config_.cache) {
    for (std::size_t j = 0; j < queryOf.size(); ++j) {
      // Starting over when full keeps memory bounded without bookkeeping per entry.
      if (cache_.size() >= config_.cacheCapacity) cache_.clear();
      cache_.emplace(keys[j], out[queryOf[j]]);
    }
  }
  stats_.calls += 1;
  stats_.edges += n;
  stats_.solved += queries.size();
  stats_.cacheHits += hits;
  stats_.badInput += badCount;
  stats_.certified += certified;
  stats_.solveSeconds += solveSeconds;
  stats_.checkSeconds += checkSeconds;
  return out;
}

SteerEdge BatchSteer::steerOne(const Pose& start, const Pose& goal) {
  const PosePair p{start, goal};
  std::vector<SteerEdge> r = steer(Span<const PosePair>(&p, 1));
  return std::move(r.front());
}

void BatchSteer::warmUp(std::size_t edges) {
  // A row of straight edges two turning radii long, each shifted by a few centimetres:
  // distinct pairs (no cache hits, no repeats) that every backend solves.
  const double r = config_.car.rho, step = 0.01 * r;
  std::vector<PosePair> pairs(edges);
  for (std::size_t i = 0; i < edges; ++i) {
    const double y = step * static_cast<double>(i);
    pairs[i] = PosePair{Pose{0.0, y, 0.0}, Pose{2 * r, y, 0.0}};
  }
  (void)steer(pairs);
  clearCache();
  resetStats();
}

SteerStats BatchSteer::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  SteerStats s = stats_;
  if (clearance_) s.checkDeviceSeconds = clearance_->deviceSeconds() - checkDeviceBase_;
  return s;
}

void BatchSteer::resetStats() {
  std::lock_guard<std::mutex> lock(mutex_);
  stats_ = SteerStats{};
  checkDeviceBase_ = clearance_ ? clearance_->deviceSeconds() : 0.0;
}

void BatchSteer::clearCache() {
  std::lock_guard<std::mutex> lock(mutex_);
  cache_.clear();
}

std::size_t BatchSteer::cacheSize() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return cache_.size();
}

ompl::geometric::PathGeometric toPathGeometric(const ompl::base::SpaceInformationPtr& si, const Trajectory& trajectory,
                                               double dt) {
  se2Space(si);
  checkTrajectory(trajectory);
  if (!positiveFinite(dt)) throw std::invalid_argument("toPathGeometric: the time step must be positive and finite");
  const double tf = trajectory.times.back();
  const double steps = std::ceil(tf / dt);
  if (!(steps < static_cast<double>(kMaxPathStates)))
    throw std::invalid_argument("toPathGeometric: more than 10^7 states for this time step");
  std::vector<double> times;
  times.reserve(static_cast<std::size_t>(steps) + 1);
  for (std::size_t k = 0; static_cast<double>(k) * dt < tf; ++k) times.push_back(static_cast<double>(k) * dt);
  times.push_back(tf);
  return pathAtTimes(si, trajectory, times);
}

ompl::geometric::PathGeometric toPathGeometricByCount(const ompl::base::SpaceInformationPtr& si,
                                                      const Trajectory& trajectory, std::size_t count) {
  se2Space(si);
  checkTrajectory(trajectory);
  if (count < 2 || count > kMaxPathStates)
    throw std::invalid_argument("toPathGeometricByCount: count must be in 2..10^7");
  const double tf = trajectory.times.back();
  std::vector<double> times(count);
  for (std::size_t k = 0; k < count; ++k) times[k] = tf * static_cast<double>(k) / static_cast<double>(count - 1);
  times.back() = tf;
  return pathAtTimes(si, trajectory, times);
}

}  // namespace gto::steer
