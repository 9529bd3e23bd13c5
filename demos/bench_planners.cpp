/// @file
/// bench_planners: our two batch planners (BatchPRMstar, BatchRRTstar, edges optimized and
/// certified by BatchSteer) against OMPL's RRT*, PRM* and BIT* (geometric, on DubinsCarSpace:
/// our robust analytic Dubins, since OMPL 1.5.2's DubinsStateSpace aborts on ordinary pairs)
/// and OMPL's control-based SST (the car integrated exactly), in the same forests, through
/// ompl::tools::Benchmark. Writes OMPL benchmark .log files (ompl_benchmark_statistics, in
/// Debian's ompl-demos package, turns them into an SQLite database), a summary table per
/// forest and planner, and optionally JSON for scripts/plot_planners.py.
///
/// Every exact solution is re-checked here, independently of the planner: densely (<= 5 cm)
/// along the path as the car drives it, Forest2D::clearance >= margin, from the start to the
/// goal. Costs are path lengths [m] measured on that re-check (see measurePath below).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>
#include <ompl/base/Planner.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/control/PathControl.h>
#include <ompl/control/SimpleSetup.h>
#include <ompl/control/SpaceInformation.h>
#include <ompl/control/StatePropagator.h>
#include <ompl/control/planners/sst/SST.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <ompl/util/String.h>

#include "gto/env/forest.h"
#include "gto/env/scenario.h"
#include "gto/steer/batch_steer.h"
#include "gto/steer/dubins_space.h"
#include "planners/batch_prm.h"
#include "planners/batch_rrtstar.h"

namespace {

/// OMPL 1.5.2's BIT* with only the progress properties that are safe to read while it plans.
/// Benchmark samples progress from a second thread; BIT*'s graph-size properties walk the
/// vertex set it is changing and crash (SIGSEGV in ImplicitGraph::numVertices, seen in runs of
/// a few seconds). The best cost and the iteration count are plain values.
class BenchBITstar : public ompl::geometric::BITstar {
 public:
  explicit BenchBITstar(const ompl::base::SpaceInformationPtr& si) : ompl::geometric::BITstar(si) {
    for (auto it = plannerProgressProperties_.begin(); it != plannerProgressProperties_.end();) {
      const bool keep = it->first.rfind("best cost", 0) == 0 || it->first.rfind("iterations", 0) == 0;
      it = keep ? std::next(it) : plannerProgressProperties_.erase(it);
    }
  }
};

namespace po = boost::program_options;
namespace ob = ompl::base;
namespace og = ompl::geometric;
namespace oc = ompl::control;
namespace ot = ompl::tools;
using gto::steer::DubinsCarSpace;
using gto::steer::Pose;

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Spacing of the independent re-check [m] (the "densely": at most 5 cm).
constexpr double kCheckStep = 0.05;
/// The times at which the summary reports the best cost so far [s].
const std::vector<double> kCostTimes = {0.010, 0.050, 0.100, 1.0};

/// A command-line mistake: exit status 2 with the message.
struct UsageError {
  std::string what;
};

/// The planners this benchmark knows, by command-line name.
enum class Kind { kBatchPrm, kBatchRrt, kRrtStar, kPrmStar, kBitStar, kSst };
struct PlannerName {
  const char* key;
  Kind kind;
};
constexpr PlannerName kPlannerNames[] = {{"batch-prm", Kind::kBatchPrm}, {"batch-rrtstar", Kind::kBatchRrt},
                                         {"rrtstar", Kind::kRrtStar},    {"prmstar", Kind::kPrmStar},
                                         {"bitstar", Kind::kBitStar},    {"sst", Kind::kSst}};

std::string plannerKeys() {
  std::string s;
  for (const auto& p : kPlannerNames) s += (s.empty() ? "" : ", ") + std::string(p.key);
  return s;
}

/// The comma-separated list, in the order given; unknown, repeated or no names are refused.
std::vector<Kind> parsePlanners(const std::string& list) {
  std::vector<Kind> out;
  std::set<std::string> seen;
  std::stringstream in(list);
  std::string name;
  while (std::getline(in, name, ',')) {
    if (name.empty()) continue;
    const PlannerName* hit = nullptr;
    for (const auto& p : kPlannerNames)
      if (name == p.key) hit = &p;
    if (hit == nullptr) throw UsageError{"unknown planner '" + name + "' (known: " + plannerKeys() + ")"};
    if (!seen.insert(name).second) throw UsageError{"planner '" + name + "' listed twice"};
    out.push_back(hit->kind);
  }
  if (out.empty()) throw UsageError{"--planners lists no planner (known: " + plannerKeys() + ")"};
  return out;
}


/// The car driven at speed v with turn rate u for t seconds from p, in closed form
/// (arc, or straight for |u t| < 1e-9, where the midpoint heading is exact to O((u t)^2)).
Pose driveCar(const Pose& p, double u, double t, double v) {
  const double dth = u * t;
  if (std::abs(dth) < 1e-9) {
    const double mid = p[2] + 0.5 * dth;
    return {p[0] + v * t * std::cos(mid), p[1] + v * t * std::sin(mid), p[2] + dth};
  }
  const double r = v / u, th1 = p[2] + dth;
  return {p[0] + r * (std::sin(th1) - std::sin(p[2])), p[1] - r * (std::cos(th1) - std::cos(p[2])), th1};
}

/// SST's propagator: the Dubins car (x' = v cos th, y' = v sin th, th' = u), exact.
class CarPropagator : public oc::StatePropagator {
 public:
  CarPropagator(oc::SpaceInformation* si, const DubinsCarSpace* space, double speed)
      : oc::StatePropagator(si), space_(space), speed_(speed) {}
  void propagate(const ob::State* state, const oc::Control* control, double duration,
                 ob::State* result) const override {
    const double u = control->as<oc::RealVectorControlSpace::ControlType>()->values[0];
    space_->setPose(result, driveCar(DubinsCarSpace::pose(state), u, duration, speed_));
  }

 private:
  const DubinsCarSpace* space_;
  double speed_;
};

/// OMPL 1.5.2's control SST reports no progress properties (and never calls the intermediate-
/// solution callback); this one adds "best cost REAL", the cost of its best exact solution so
/// far. solve() hands SST a termination condition that, evaluated by SST's own loop once per
/// iteration, copies SST's best solution cost (set only by exact solutions) into an atomic:
/// read in the planner's thread, polled by Benchmark from another without a data race.
class SstWithProgress : public oc::SST {
 public:
  explicit SstWithProgress(const oc::SpaceInformationPtr& si) : oc::SST(si) {
    addPlannerProgressProperty("best cost REAL", [this] { return ompl::toString(best_.load()); });
  }
  ob::PlannerStatus solve(const ob::PlannerTerminationCondition& ptc) override {
    const ob::PlannerTerminationCondition watched([this, &ptc] {
      const double c = prevSolutionCost_.value();
      if (std::isfinite(c) && c < best_.load()) best_.store(c);
      return ptc();
    });
    return oc::SST::solve(watched);
  }
  void clear() override {
    oc::SST::clear();
    best_.store(kInf);
  }
  /// The best exact solution's cost so far [m]; infinity without one.
  double best() const { return best_.load(); }

 private:
  std::atomic<double> best_{kInf};
};

/// The independent re-check of one returned path.
struct PathCheck {
  bool ok = false;                ///< clear of the trees by margin everywhere, start to goal
  double length = kInf;           ///< path length [m] (see measurePath)
  double minClearance = kInf;     ///< least clearance over the checked points [m]
  double goalGap = 0;             ///< analytic Dubins length from the path's end to the goal [m]
  std::size_t points = 0;         ///< points checked
  std::string why;                ///< why not ok
};

/// Adds point q to the check.
void checkPoint(const gto::env::Forest2D& forest, double margin, const Pose& q, PathCheck* c) {
  const double cl = std::isfinite(q[0]) && std::isfinite(q[1]) ? forest.clearance(q[0], q[1]) : -kInf;
  ++c->points;
  if (cl < c->minClearance) c->minClearance = cl;
  if (!(cl >= margin) && c->why.empty()) {
    std::ostringstream s;
    s << "clearance " << cl << " m < margin " << margin << " m at (" << q[0] << ", " << q[1] << ")";
    c->why = s.str();
  }
}

/// Start and end of a path against the problem's start and goal; goalTol in Dubins length [m].
void checkEnds(const DubinsCarSpace& space, const Pose& first, const Pose& last, const Pose& start,
               const Pose& goal, double goalTol, PathCheck* c) {
  if (std::hypot(first[0] - start[0], first[1] - start[1]) > 1e-6 ||
      std::abs(std::remainder(first[2] - start[2], 2 * M_PI)) > 1e-6)
    c->why = c->why.empty() ? "path does not begin at the start" : c->why;
  c->goalGap = gto::steer::analyticDubinsPath(last, goal, space.rho()).length();
  if (!(c->goalGap <= goalTol)) {
    std::ostringstream s;
    s << "path ends " << c->goalGap << " m (Dubins) from the goal";
    c->why = c->why.empty() ? s.str() : c->why;
  }
}

/// A geometric path. dense: its states are the optimized trajectories' dense states (our
/// planners, a few cm apart), checked along the chords between them, split to <= 5 cm (a
/// chord of length s on a curve of radius >= rho is within s^2 / (8 rho) of it); length is
/// the chord sum. Otherwise (OMPL's planners) consecutive states are joined by the analytic
/// Dubins path the space interpolates, sampled at <= 5 cm; length is the sum of Dubins lengths.
PathCheck checkGeometric(const DubinsCarSpace& space, const gto::env::Forest2D& forest, double margin,
                         const og::PathGeometric& path, bool dense, const Pose& start, const Pose& goal) {
  PathCheck c;
  const std::size_t n = path.getStateCount();
  if (n == 0) {
    c.why = "empty path";
    return c;
  }
  c.length = 0;
  ob::State* tmp = space.allocState();
  checkPoint(forest, margin, DubinsCarSpace::pose(path.getState(0)), &c);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const ob::State* a = path.getState(i);
    const ob::State* b = path.getState(i + 1);
    const Pose pa = DubinsCarSpace::pose(a), pb = DubinsCarSpace::pose(b);
    const double len = dense ? std::hypot(pb[0] - pa[0], pb[1] - pa[1]) : space.distance(a, b);
    if (!std::isfinite(len)) {
      c.why = c.why.empty() ? "non-finite segment" : c.why;
      c.length = kInf;
      break;
    }
    c.length += len;
    const auto steps = static_cast<std::size_t>(std::ceil(len / kCheckStep));
    for (std::size_t k = 1; k <= steps; ++k) {
      const double t = double(k) / double(steps);
      if (dense) {
        checkPoint(forest, margin, {pa[0] + t * (pb[0] - pa[0]), pa[1] + t * (pb[1] - pa[1]), pb[2]}, &c);
      } else {
        space.interpolate(a, b, t, tmp);
        checkPoint(forest, margin, DubinsCarSpace::pose(tmp), &c);
      }
    }
    if (steps == 0) checkPoint(forest, margin, pb, &c);
  }
  space.freeState(tmp);
  checkEnds(space, DubinsCarSpace::pose(path.getState(0)), DubinsCarSpace::pose(path.getState(n - 1)), start,
            goal, 1e-6 * (1 + space.rho()), &c);
  c.ok = c.why.empty();
  return c;
}

/// SST's path: each control re-driven here (driveCar) from its segment's first state, sampled
/// at <= 5 cm, and its end compared with the path's next state (1e-6 m, 1e-6 rad); length is
/// the sum of speed * duration. The goal counts as reached within goalTol (Dubins length).
PathCheck checkControl(const DubinsCarSpace& space, const gto::env::Forest2D& forest, double margin,
                       const oc::PathControl& path, double speed, const Pose& start, const Pose& goal,
                       double goalTol) {
  PathCheck c;
  auto& p = const_cast<oc::PathControl&>(path);  // OMPL 1.5 has no const accessors
  const auto& states = p.getStates();
  const auto& controls = p.getControls();
  const auto& durations = p.getControlDurations();
  if (states.empty() || controls.size() + 1 != states.size() || durations.size() != controls.size()) {
    c.why = "malformed control path";
    return c;
  }
  c.length = 0;
  checkPoint(forest, margin, DubinsCarSpace::pose(states[0]), &c);
  for (std::size_t i = 0; i < controls.size(); ++i) {
    const Pose a = DubinsCarSpace::pose(states[i]);
    const double u = controls[i]->as<oc::RealVectorControlSpace::ControlType>()->values[0];
    const double d = durations[i], len = speed * d;
    c.length += len;
    const auto steps = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(len / kCheckStep)));
    for (std::size_t k = 1; k <= steps; ++k) checkPoint(forest, margin, driveCar(a, u, d * k / steps, speed), &c);
    const Pose e = driveCar(a, u, d, speed), b = DubinsCarSpace::pose(states[i + 1]);
    if ((std::hypot(e[0] - b[0], e[1] - b[1]) > 1e-6 || std::abs(std::remainder(e[2] - b[2], 2 * M_PI)) > 1e-6) &&
        c.why.empty())
      c.why = "control " + std::to_string(i) + " does not lead to the next state";
  }
  checkEnds(space, DubinsCarSpace::pose(states.front()), DubinsCarSpace::pose(states.back()), start, goal,
            goalTol, &c);
  c.ok = c.why.empty();
  return c;
}

/// One run as read back from the benchmark's records.
struct RunRecord {
  bool solved = false;        ///< exact solution
  bool recheckFailed = false; ///< exact solution that failed the re-check
  double time = 0;            ///< duration of the solve call [s]
  double firstSolution = kInf;  ///< first progress sample with a finite best cost [s]
  double cost = kInf;         ///< measured length of the returned path [m] (solved runs)
  double finalBest = kInf;    ///< the planner's own best cost after the run [m]
  double steerSolved = 0, cacheHits = 0;
  double goalGap = 0;         ///< SST: Dubins length from the path's end to the goal [m]
  std::vector<std::pair<double, double>> progress;  ///< (time [s], best cost [m])

  /// The planner's best cost at time t [s]: the last sample at or before t; after the run
  /// ended, its final best cost.
  double costAt(double t) const {
    if (t >= time) return finalBest;
    double c = kInf;
    for (const auto& s : progress) {
      if (s.first > t) break;
      c = s.second;
    }
    return c;
  }
};

double parseDouble(const std::map<std::string, std::string>& m, const std::string& key, double fallback) {
  const auto it = m.find(key);
  if (it == m.end() || it->second.empty()) return fallback;
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  return end == it->second.c_str() ? fallback : v;
}

/// Median; infinity counts as the largest value (NaN never occurs here).
double median(std::vector<double> v) {
  if (v.empty()) return kInf;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

/// The runs of every planner of a recorded experiment.
std::vector<std::pair<std::string, std::vector<RunRecord>>> readExperiment(const ot::Benchmark& b) {
  std::vector<std::pair<std::string, std::vector<RunRecord>>> out;
  const auto& exp = b.getRecordedExperimentData();
  for (const auto& pl : exp.planners) {
    std::vector<RunRecord> runs;
    for (std::size_t j = 0; j < pl.runs.size(); ++j) {
      const auto& r = pl.runs[j];
      RunRecord rec;
      rec.solved = parseDouble(r, "solved BOOLEAN", 0) != 0;
      rec.time = parseDouble(r, "time REAL", 0);
      rec.cost = rec.solved ? parseDouble(r, "path length REAL", kInf) : kInf;
      rec.recheckFailed = rec.solved && parseDouble(r, "path recheck ok BOOLEAN", 0) == 0;
      rec.finalBest = parseDouble(r, "final best cost REAL", kInf);
      rec.steerSolved = parseDouble(r, "steer edges solved INTEGER", 0);
      rec.cacheHits = parseDouble(r, "steer cache hits INTEGER", 0);
      rec.goalGap = parseDouble(r, "goal gap REAL", 0);
      if (j < pl.runsProgressData.size()) {
        for (const auto& s : pl.runsProgressData[j]) {
          const double t = parseDouble(s, "time REAL", kInf);
          double c = parseDouble(s, "best cost REAL", kInf);
          c = std::min(c, parseDouble(s, "best cost DOUBLE", kInf));  // BIT*'s spelling
          if (!std::isfinite(t)) continue;
          rec.progress.emplace_back(t, std::isfinite(c) ? c : kInf);
          if (std::isfinite(c) && !std::isfinite(rec.firstSolution)) rec.firstSolution = t;
        }
      }
      // Solved between the last sample and the end of the call: the call's end bounds it.
      if (rec.solved && !std::isfinite(rec.firstSolution)) rec.firstSolution = rec.time;
      if (!std::isfinite(rec.finalBest) && rec.solved) rec.finalBest = rec.cost;
      runs.push_back(std::move(rec));
    }
    out.emplace_back(pl.name, std::move(runs));
  }
  return out;
}

/// What the command line asks for.
struct Options {
  double time = 1.0;
  int runs = 5;
  std::string backend = "auto";
  int intervals = 16;
  std::string precision = "float";           ///< our solver's arithmetic
  std::vector<std::string> params;           ///< NAME=VALUE for our planners
  double range = 0;
  double updateStep = 0.005;
  double sstStep = 0.1, sstGoalTol = 0, sstSelection = 0, sstPruning = 0;
  bool verbose = false;
};

/// Sets the NAME=VALUE parameters on one of our planners: those it declares (a name none of
/// them declares is refused after they are made); a value it refuses is a usage error.
void setOurParams(ob::Planner& p, const std::vector<std::string>& params) {
  for (const std::string& kv : params) {
    const std::size_t eq = kv.find('=');
    const std::string name = kv.substr(0, eq), value = kv.substr(eq + 1);
    if (p.params().hasParam(name) && !p.params().setParam(name, value))
      throw UsageError{"cannot set " + p.getName() + "'s " + name + " to '" + value + "'"};
  }
}

/// Benchmarks the planners on one scenario; returns the forest's JSON.
nlohmann::json benchmarkScenario(const gto::env::Scenario& sc, const std::string& tag,
                                 const std::vector<Kind>& kinds, const Options& opt, const std::string& logPrefix) {
  const gto::env::Rect& b = sc.forest.bounds();
  const gto::env::Forest2D& forest = sc.forest;
  const double margin = sc.margin;
  auto validity = [&forest, margin](const ob::State* s) {
    const auto p = DubinsCarSpace::pose(s);
    return std::isfinite(p[0]) && std::isfinite(p[1]) && forest.clearance(p[0], p[1]) >= margin;
  };
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, b.xmin);
  bounds.setLow(1, b.ymin);
  bounds.setHigh(0, b.xmax);
  bounds.setHigh(1, b.ymax);

  std::printf("\nforest %s: %s (%zu trees, %.0f x %.0f m, rho %.2f m, margin %.2f m)\n", tag.c_str(),
              sc.name.c_str(), sc.forest.trees().size(), b.xmax - b.xmin, b.ymax - b.ymin, sc.rho, sc.margin);

  std::vector<std::pair<std::string, std::vector<RunRecord>>> results;
  std::vector<std::string> logs;
  ot::Benchmark::Request req(opt.time, 4096.0, static_cast<unsigned>(opt.runs), opt.updateStep, /*displayProgress=*/false,
                             /*saveConsoleOutput=*/false, /*simplify=*/false);

  // --- geometric planners: ours and OMPL's, one SimpleSetup on DubinsCarSpace ---------------
  const bool anyGeometric = std::any_of(kinds.begin(), kinds.end(), [](Kind k) { return k != Kind::kSst; });
  if (anyGeometric) {
    auto space = std::make_shared<DubinsCarSpace>(sc.rho, sc.speed);
    space->setBounds(bounds);
    og::SimpleSetup ss(space);
    ss.setStateValidityChecker(validity);
    // DiscreteMotionValidator steps of <= 5 cm along the Dubins path (the default, 1% of the
    // maximum extent, is about 2 m here: far coarser than the re-check).
    ss.getSpaceInformation()->setStateValidityCheckingResolution(kCheckStep / space->getMaximumExtent());
    ob::ScopedState<> start(space), goal(space);
    gto::steer::setSe2Pose(*space, start.get(), sc.start);
    gto::steer::setSe2Pose(*space, goal.get(), sc.goal);
    ss.setStartAndGoalStates(start, goal);
    const ob::SpaceInformationPtr& si = ss.getSpaceInformation();
    ss.setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));

    std::shared_ptr<gto::steer::BatchSteer> steer;
    const bool ours = std::any_of(kinds.begin(), kinds.end(),
                                  [](Kind k) { return k == Kind::kBatchPrm || k == Kind::kBatchRrt; });
    if (ours) {
      gto::steer::BatchSteerConfig cfg;
      cfg.backend = opt.backend;
      cfg.solve.intervals = opt.intervals;
      cfg.solve.starts = 0;  // the analytic Dubins path as the only initial guess
      cfg.solve.dubinsWarmStart = true;
      cfg.solve.precision = opt.precision == "float" ? gto::Precision::kFloat : gto::Precision::kDouble;
      cfg.car = {sc.speed, sc.rho};
      cfg.forest = &sc.forest;
      cfg.margin = sc.margin;
      steer = std::make_shared<gto::steer::BatchSteer>(cfg);
      std::printf("backend: %s (%s), N = %d, %s%s\n", steer->backendName(), steer->backendNote().c_str(), opt.intervals,
                  opt.precision.c_str(),
                  std::string(steer->backendName()) == "cuda" ? "" : ": no GPU in use, steering on the CPU");
      // Warm the backend (kernels loaded, buffers sized) before Benchmark measures memory and
      // time: one-time costs are not the planners'.
      steer->warmUp();
    }

    ot::Benchmark bench(ss, "bench_planners " + sc.name);
    std::map<const ob::Planner*, bool> dense;
    for (Kind k : kinds) {
      ob::PlannerPtr p;
      switch (k) {
        case Kind::kBatchPrm:
          p = std::make_shared<gto::planners::BatchPRMstar>(si, steer);
          dense[p.get()] = true;
          break;
        case Kind::kBatchRrt: {
          auto q = std::make_shared<gto::planners::BatchRRTstar>(si, steer);
          if (opt.range > 0) q->setRange(opt.range);
          p = q;
          dense[p.get()] = true;
          break;
        }
        case Kind::kRrtStar: {
          auto q = std::make_shared<og::RRTstar>(si);
          if (opt.range > 0) q->setRange(opt.range);
          p = q;
          break;
        }
        case Kind::kPrmStar:
          p = std::make_shared<og::PRMstar>(si);
          break;
        case Kind::kBitStar:
          p = std::make_shared<BenchBITstar>(si);
          break;
        case Kind::kSst:
          continue;
      }
      if (dense.count(p.get()) != 0) setOurParams(*p, opt.params);
      dense.emplace(p.get(), false);
      if (!ss.getPlanner()) ss.setPlanner(p);  // so that SimpleSetup::setup() allocates no default planner
      bench.addPlanner(p);
    }
    for (const std::string& kv : opt.params) {
      const std::string name = kv.substr(0, kv.find('='));
      const bool declared = std::any_of(dense.begin(), dense.end(), [&](const auto& d) {
        return d.second && d.first->params().hasParam(name);
      });
      if (!declared) throw UsageError{"--param: none of the batch planners benchmarked has a parameter '" + name + "'"};
    }
    bench.setPreRunEvent([steer](const ob::PlannerPtr&) {
      if (steer) {
        steer->clearCache();
        steer->resetStats();
      }
    });
    const Pose sPose = sc.start, gPose = sc.goal;
    bench.setPostRunEvent([&, steer](const ob::PlannerPtr& planner, ot::Benchmark::RunProperties& run) {
      const gto::steer::SteerStats st = steer ? steer->stats() : gto::steer::SteerStats{};
      const bool mine = dense[planner.get()];
      run["steer edges solved INTEGER"] = std::to_string(mine ? st.solved : 0);
      run["steer cache hits INTEGER"] = std::to_string(mine ? st.cacheHits : 0);
      const auto& props = planner->getPlannerProgressProperties();
      for (const char* key : {"best cost REAL", "best cost DOUBLE"}) {
        const auto it = props.find(key);
        if (it != props.end()) run["final best cost REAL"] = it->second();
      }
      const ob::ProblemDefinitionPtr& pdef = planner->getProblemDefinition();
      if (pdef && pdef->hasExactSolution()) {
        const auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
        const PathCheck c = checkGeometric(*space, forest, margin, *path, mine, sPose, gPose);
        run["path length REAL"] = ompl::toString(c.length);
        run["path recheck ok BOOLEAN"] = c.ok ? "1" : "0";
        run["path min clearance REAL"] = ompl::toString(c.minClearance);
        run["path recheck points INTEGER"] = std::to_string(c.points);
        if (!c.ok) std::fprintf(stderr, "  re-check failed: %s: %s\n", planner->getName().c_str(), c.why.c_str());
      }
    });
    bench.benchmark(req);
    const std::string log = logPrefix + "-" + tag + ".log";
    if (!bench.saveResultsToFile(log.c_str())) throw std::runtime_error("cannot write " + log);
    logs.push_back(log);
    for (auto& r : readExperiment(bench)) results.push_back(std::move(r));
  }

  // --- SST: control-based, its own SimpleSetup and Benchmark ------------------------------
  if (std::find(kinds.begin(), kinds.end(), Kind::kSst) != kinds.end()) {
    auto space = std::make_shared<DubinsCarSpace>(sc.rho, sc.speed);
    space->setBounds(bounds);
    auto cspace = std::make_shared<oc::RealVectorControlSpace>(space, 1);
    ob::RealVectorBounds ub(1);
    ub.setLow(-sc.speed / sc.rho);
    ub.setHigh(sc.speed / sc.rho);
    cspace->setBounds(ub);
    oc::SimpleSetup cs(cspace);
    cs.setStateValidityChecker(validity);
    const oc::SpaceInformationPtr& si = cs.getSpaceInformation();
    si->setStatePropagator(std::make_shared<CarPropagator>(si.get(), space.get(), sc.speed));
    // Steps of sstStep metres, checked at every step; controls last 1 .. rho / step steps
    // (at most rho of driving: a turn of at most 1 rad, along which the Dubins length between
    // the segment's ends is the arc length, so SST's cost is the length driven).
    const double dt = opt.sstStep / sc.speed;
    si->setPropagationStepSize(dt);
    si->setMinMaxControlDuration(1, std::max(1u, static_cast<unsigned>(std::floor(sc.rho / opt.sstStep))));
    ob::ScopedState<> start(space), goal(space);
    gto::steer::setSe2Pose(*space, start.get(), sc.start);
    gto::steer::setSe2Pose(*space, goal.get(), sc.goal);
    const double goalTol = opt.sstGoalTol > 0 ? opt.sstGoalTol : 0.2 * sc.rho;
    cs.setStartAndGoalStates(start, goal, goalTol);
    cs.setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
    auto sst = std::make_shared<SstWithProgress>(si);
    sst->setSelectionRadius(opt.sstSelection > 0 ? opt.sstSelection : 0.4 * sc.rho);
    sst->setPruningRadius(opt.sstPruning > 0 ? opt.sstPruning : 0.2 * sc.rho);
    cs.setPlanner(sst);
    SstWithProgress* sstp = sst.get();

    ot::Benchmark bench(cs, "bench_planners " + sc.name + " (control)");
    bench.addPlanner(sst);
    const Pose sPose = sc.start, gPose = sc.goal;
    const double speed = sc.speed;
    bench.setPostRunEvent([&, sstp](const ob::PlannerPtr& planner, ot::Benchmark::RunProperties& run) {
      run["steer edges solved INTEGER"] = "0";
      run["steer cache hits INTEGER"] = "0";
      const ob::ProblemDefinitionPtr& pdef = planner->getProblemDefinition();
      if (pdef && pdef->hasExactSolution()) {
        const auto* path = pdef->getSolutionPath()->as<oc::PathControl>();
        const PathCheck c = checkControl(*space, forest, margin, *path, speed, sPose, gPose, goalTol);
        run["path length REAL"] = ompl::toString(c.length);
        run["path recheck ok BOOLEAN"] = c.ok ? "1" : "0";
        run["path min clearance REAL"] = ompl::toString(c.minClearance);
        run["path recheck points INTEGER"] = std::to_string(c.points);
        run["goal gap REAL"] = ompl::toString(c.goalGap);
        if (!c.ok) std::fprintf(stderr, "  re-check failed: %s: %s\n", planner->getName().c_str(), c.why.c_str());
      }
      run["final best cost REAL"] = ompl::toString(sstp->best());
    });
    bench.benchmark(req);
    const std::string log = logPrefix + "-" + tag + "-control.log";
    if (!bench.saveResultsToFile(log.c_str())) throw std::runtime_error("cannot write " + log);
    logs.push_back(log);
    for (auto& r : readExperiment(bench)) results.push_back(std::move(r));
  }

  // --- summary ------------------------------------------------------------------------------
  double bestCost = kInf;  // the best re-checked final cost of this forest, over all runs
  for (const auto& [name, runs] : results)
    for (const auto& r : runs)
      if (r.solved && !r.recheckFailed) bestCost = std::min(bestCost, r.cost);

  auto cell = [](double v, const char* fmt) {
    char buf[32];
    if (!std::isfinite(v)) return std::string("-");
    std::snprintf(buf, sizeof buf, fmt, v);
    return std::string(buf);
  };
  std::printf("\n%-26s %7s %7s %9s %10s %7s", "planner", "solved", "recheck", "first ms", "cost m", "rel");
  for (double t : kCostTimes) std::printf(" %9s", (cell(1e3 * t, "%.0f") + " ms").c_str());
  std::printf(" %10s\n", "edges");

  nlohmann::json jp = nlohmann::json::array();
  // The plot's time grid: to the time limit, or to the longest run where one overran it (a
  // planner's round, once sent, is not interrupted), so that late first solutions show.
  double tEnd = opt.time;
  for (const auto& pr : results)
    for (const auto& r : pr.second) tEnd = std::max(tEnd, r.time);
  std::vector<double> grid;
  for (double t = opt.updateStep; t < tEnd - 1e-12; t += opt.updateStep) grid.push_back(t);
  grid.push_back(tEnd);
  for (const auto& [name, runs] : results) {
    std::size_t solved = 0, failed = 0;
    std::vector<double> first, cost, edges, hits;
    for (const auto& r : runs) {
      solved += r.solved;
      failed += r.recheckFailed;
      first.push_back(r.firstSolution);
      cost.push_back(r.cost);
      edges.push_back(r.steerSolved);
      hits.push_back(r.cacheHits);
    }
    const double mFirst = median(first), mCost = median(cost);
    const double rel = std::isfinite(bestCost) && bestCost > 0 ? mCost / bestCost : kInf;
    char solvedCell[32], failCell[32];
    std::snprintf(solvedCell, sizeof solvedCell, "%zu/%zu", solved, runs.size());
    std::snprintf(failCell, sizeof failCell, "%zu", failed);
    std::printf("%-26s %7s %7s %9s %10s %7s", name.c_str(), solvedCell, failCell, cell(1e3 * mFirst, "%.1f").c_str(),
                cell(mCost, "%.3f").c_str(), cell(rel, "%.4f").c_str());
    nlohmann::json at = nlohmann::json::object();
    for (double t : kCostTimes) {
      std::vector<double> c;
      for (const auto& r : runs) c.push_back(r.costAt(t));
      const double m = t <= opt.time + 1e-12 ? median(c) : kInf;
      std::printf(" %9s", t <= opt.time + 1e-12 ? cell(m, "%.3f").c_str() : "n/a");
      at[cell(t, "%g")] = t <= opt.time + 1e-12 ? num(m) : nlohmann::json();
    }
    std::printf(" %10s\n", cell(median(edges), "%.0f").c_str());

    nlohmann::json curve = nlohmann::json::array();
    for (double t : grid) {
      std::vector<double> c;
      for (const auto& r : runs) c.push_back(r.costAt(t));
      curve.push_back(num(median(c)));
    }
    nlohmann::json jr = nlohmann::json::array();
    for (const auto& r : runs)
      jr.push_back({{"solved", r.solved},
                    {"recheck_failed", r.recheckFailed},
                    {"time_s", r.time},
                    {"first_solution_s", num(r.firstSolution)},
                    {"cost_m", num(r.cost)},
                    {"final_best_cost_m", num(r.finalBest)},
                    {"edges_solved", r.steerSolved},
                    {"cache_hits", r.cacheHits},
                    {"goal_gap_m", r.goalGap}});
    jp.push_back({{"name", name},
                  {"runs", runs.size()},
                  {"solved", solved},
                  {"solved_share", runs.empty() ? 0.0 : double(solved) / double(runs.size())},
                  {"recheck_failures", failed},
                  {"median_first_solution_s", num(mFirst)},
                  {"median_cost_m", num(mCost)},
                  {"cost_relative_to_best", num(rel)},
                  {"median_cost_at_s", at},
                  {"median_edges_solved", median(edges)},
                  {"median_cache_hits", median(hits)},
                  {"progress", {{"t_s", grid}, {"median_cost_m", curve}}},
                  {"per_run", jr}});
  }
  std::printf("best re-checked cost in this forest: %s m; logs:", cell(bestCost, "%.3f").c_str());
  for (const auto& l : logs) std::printf(" %s", l.c_str());
  std::printf("\n");
  return {{"forest", tag},
          {"scenario", sc.name},
          {"trees", sc.forest.trees().size()},
          {"rho_m", sc.rho},
          {"margin_m", sc.margin},
          {"best_cost_m", num(bestCost)},
          {"logs", logs},
          {"planners", jp}};
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenarioFile, planners = "batch-prm,batch-rrtstar,rrtstar,prmstar,bitstar,sst", logPrefix = "bench_planners",
                            json;
  Options opt;
  double size = 100, rho = 5;
  int trees = 150, forests = 1;
  std::uint64_t seed = 1;
  po::options_description desc(
      "bench_planners: our batch planners (BatchPRMstar, BatchRRTstar) against OMPL's RRT*, PRM*, BIT*\n"
      "(geometric, on our robust analytic Dubins space) and SST (control-based), in the same forests,\n"
      "through ompl::tools::Benchmark. Writes one OMPL .log per forest (and one for SST), read by\n"
      "ompl_benchmark_statistics (Debian's ompl-demos), prints a summary table per forest and planner,\n"
      "and optionally JSON (scripts/plot_planners.py plots it). Every exact solution is re-checked\n"
      "densely (<= 5 cm) against the trees. Default forest: generated, 100 m x 100 m, 150 trees, rho 5 m.\n"
      "\nOptions");
  desc.add_options()("help,h", "print this help and exit")
      ("scenario", po::value(&scenarioFile), "JSON scenario file (format: include/gto/env/scenario.h); default: generated forests")
      ("forests", po::value(&forests)->default_value(forests), "generated forests, seeds --seed, --seed + 1, ...")
      ("seed", po::value(&seed)->default_value(seed), "seed of the first generated forest (and of OMPL's sampling)")
      ("trees", po::value(&trees)->default_value(trees), "trees per generated forest")
      ("size", po::value(&size)->default_value(size), "side of the generated square forests [m]")
      ("rho", po::value(&rho)->default_value(rho), "minimum turning radius of the generated scenarios [m]")
      ("time", po::value(&opt.time)->default_value(opt.time), "planning time per run [s]")
      ("runs", po::value(&opt.runs)->default_value(opt.runs), "runs per planner and forest")
      ("planners", po::value(&planners)->default_value(planners),
       "comma-separated: batch-prm, batch-rrtstar, rrtstar, prmstar, bitstar, sst")
      ("backend", po::value(&opt.backend)->default_value(opt.backend), "our planners' steering: auto | cuda | parallel | serial")
      ("intervals,n", po::value(&opt.intervals)->default_value(opt.intervals), "collocation intervals per edge (ours)")
      ("precision", po::value(&opt.precision)->default_value(opt.precision), "our solver's arithmetic: float | double (float: 1e-5 relative to double in cost on the "
       "default forest; docs/benchmarks.md)")
      ("param", po::value(&opt.params)->composing(),
       "NAME=VALUE: a parameter of our planners (repeatable), set on each of them that declares it, e.g. "
       "initial_samples=50 (names: planners/batch_prm.h, batch_rrtstar.h)")
      ("range", po::value(&opt.range)->default_value(opt.range),
       "extension range of RRT* and BatchRRTstar [m] (0: 0.2 x the space's maximum extent, OMPL's rule)")
      ("update", po::value(&opt.updateStep)->default_value(opt.updateStep), "progress sampling period [s]")
      ("sst-step", po::value(&opt.sstStep)->default_value(opt.sstStep), "SST's propagation step [m of driving]")
      ("sst-goal-tol", po::value(&opt.sstGoalTol)->default_value(opt.sstGoalTol),
       "SST's goal tolerance, Dubins length to the goal [m] (0: 0.2 rho)")
      ("sst-selection", po::value(&opt.sstSelection)->default_value(opt.sstSelection), "SST's selection radius [m] (0: 0.4 rho)")
      ("sst-pruning", po::value(&opt.sstPruning)->default_value(opt.sstPruning), "SST's pruning radius [m] (0: 0.2 rho)")
      ("log", po::value(&logPrefix)->default_value(logPrefix),
       "prefix of the .log files: PREFIX-<forest>.log, PREFIX-<forest>-control.log")
      ("json", po::value(&json), "JSON summary to write (per forest and planner, with median cost-vs-time curves)")
      ("verbose,v", po::bool_switch(&opt.verbose), "OMPL's messages outside the benchmark runs (default: errors only)");
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, desc), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    std::cerr << "bench_planners: " << e.what() << "\n(see --help)\n";
    return 2;
  }
  if (vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  try {
    const std::vector<Kind> kinds = parsePlanners(planners);
    if (!(opt.time > 0) || !std::isfinite(opt.time)) throw UsageError{"--time must be positive"};
    if (opt.runs < 1) throw UsageError{"--runs must be at least 1"};
    if (forests < 1) throw UsageError{"--forests must be at least 1"};
    if (vm.count("scenario") && !vm["forests"].defaulted()) throw UsageError{"--scenario and --forests exclude each other"};
    if (trees < 0) throw UsageError{"--trees must be >= 0"};
    if (!(size > 0) || !std::isfinite(size)) throw UsageError{"--size must be positive"};
    if (!(rho > 0) || !std::isfinite(rho)) throw UsageError{"--rho must be positive"};
    if (opt.backend != "auto" && opt.backend != "cuda" && opt.backend != "parallel" && opt.backend != "serial")
      throw UsageError{"unknown backend '" + opt.backend + "' (auto, cuda, parallel, serial)"};
    if (opt.precision != "double" && opt.precision != "float") throw UsageError{"--precision must be double or float"};
    for (const std::string& kv : opt.params)
      if (kv.find('=') == std::string::npos || kv.front() == '=') throw UsageError{"--param wants NAME=VALUE, not '" + kv + "'"};
    if (!(opt.range >= 0) || !std::isfinite(opt.range)) throw UsageError{"--range must be >= 0"};
    if (!(opt.updateStep >= 0.001) || !(opt.updateStep <= opt.time))
      throw UsageError{"--update must be in [0.001 s, --time]"};
    if (!(opt.sstStep > 0) || !std::isfinite(opt.sstStep)) throw UsageError{"--sst-step must be positive"};
    for (double v : {opt.sstGoalTol, opt.sstSelection, opt.sstPruning})
      if (!(v >= 0) || !std::isfinite(v)) throw UsageError{"--sst-goal-tol, --sst-selection and --sst-pruning must be >= 0"};
    if (logPrefix.empty()) throw UsageError{"--log must not be empty"};
    ompl::msg::setLogLevel(opt.verbose ? ompl::msg::LOG_INFO : ompl::msg::LOG_ERROR);
    ompl::RNG::setSeed(seed == 0 ? 1 : static_cast<std::uint_fast32_t>(seed));

    std::vector<std::pair<gto::env::Scenario, std::string>> scenarios;
    if (!scenarioFile.empty()) {
      gto::env::Scenario s = gto::env::loadScenario(scenarioFile);
      if (s.name.empty()) s.name = scenarioFile;
      scenarios.emplace_back(std::move(s), "scenario");
    } else {
      for (int k = 0; k < forests; ++k)
        scenarios.emplace_back(gto::env::cornerToCornerScenario(size, trees, rho, seed + static_cast<std::uint64_t>(k)),
                               "seed" + std::to_string(seed + static_cast<std::uint64_t>(k)));
    }
    std::printf("bench_planners: %zu forest(s), %d run(s) of %.3g s per planner, planners %s\n", scenarios.size(),
                opt.runs, opt.time, planners.c_str());
    nlohmann::json out = {{"time_s", opt.time}, {"runs", opt.runs}, {"update_s", opt.updateStep},
                          {"backend", opt.backend}, {"forests", nlohmann::json::array()}};
    for (const auto& [sc, tag] : scenarios) out["forests"].push_back(benchmarkScenario(sc, tag, kinds, opt, logPrefix));
    if (!json.empty()) {
      std::ofstream f(json);
      f << out.dump(1) << "\n";
      if (!f) throw std::runtime_error("cannot write " + json);
      std::printf("wrote %s\n", json.c_str());
    }
    return 0;
  } catch (const UsageError& e) {
    std::cerr << "bench_planners: " << e.what << "\n(see --help)\n";
    return 2;
  } catch (const gto::env::ScenarioError& e) {
    std::cerr << "bench_planners: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "bench_planners: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "bench_planners: " << e.what() << "\n";
    return 1;
  }
}
