/// @file
/// forest_dubins: plans a forward-only car (Dubins, rho_min) from a start pose to a goal pose
/// through a forest of circular trees with one of our batch planners, whose edges are
/// optimized, certified trajectories (BatchSteer on the GPU when there is one, else on all
/// CPU cores). Prints progress and a summary, re-checks the final path independently of the
/// planner, and writes an SVG (trees, roadmap or tree, path with headings) and a JSON file
/// (the path's states, times and turn rates, and every edge's optimized knots).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>
#include <ompl/base/PlannerData.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "gto/env/forest.h"
#include "gto/env/scenario.h"
#include "gto/models/dubins_path.h"
#include "gto/steer/batch_steer.h"
#include "gto/steer/dubins_space.h"
#include "planners/batch_prm.h"
#include "planners/batch_rrtstar.h"

namespace {

namespace po = boost::program_options;
namespace ob = ompl::base;
using Clock = std::chrono::steady_clock;

/// A command-line mistake: exit status 2 with the message.
struct UsageError {
  std::string what;
};

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }


/// A pose of the path as the JSON and the summary need it.
struct PathPoint {
  double x, y, theta, t, u;  ///< position [m], heading [rad], time [s], turn rate [rad/s]
};

/// The path's poses with exact times and turn rates, from the optimized trajectories of its
/// edges (Trajectory::stateAt and controlAt): every knot, and between knots at most dt
/// seconds apart; edge k's times are offset by the durations of edges 0 .. k-1.
std::vector<PathPoint> trajectoryPoints(const std::vector<gto::Trajectory>& edges, double dt) {
  std::vector<PathPoint> pts;
  double offset = 0;
  auto add = [&](const gto::Trajectory& tr, double t) {
    const auto s = tr.stateAt(t);
    pts.push_back({s[0], s[1], s[2], offset + t, tr.controlAt(t)});
  };
  for (const gto::Trajectory& tr : edges) {
    for (std::size_t k = 0; k + 1 < tr.times.size(); ++k) {
      const double a = tr.times[k], b = tr.times[k + 1];
      const int m = std::max(1, static_cast<int>(std::ceil((b - a) / dt)));
      for (int i = 0; i < m; ++i) add(tr, a + (b - a) * i / m);
    }
    offset += tr.times.empty() ? 0.0 : tr.times.back();
  }
  if (!edges.empty() && !edges.back().times.empty()) {  // the goal: the last edge's last knot
    offset -= edges.back().times.back();
    add(edges.back(), edges.back().times.back());
  }
  return pts;
}

/// SVG y axis points down: flip about the bounds.
struct SvgFrame {
  double ymax;
  double y(double v) const { return ymax - v; }
};

void writeSvg(const std::string& file, const gto::env::Scenario& sc, const ob::PlannerData& data,
              const std::vector<PathPoint>& path, double cost, const std::string& title) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error("cannot write " + file);
  const gto::env::Rect& b = sc.forest.bounds();
  const double w = b.xmax - b.xmin, h = b.ymax - b.ymin, pad = 0.02 * std::max(w, h);
  const SvgFrame f{b.ymax + b.ymin};
  const double px = 800.0 / (w + 2 * pad);
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"800\" height=\"" << int(px * (h + 2 * pad) + 30)
      << "\" viewBox=\"" << b.xmin - pad << ' ' << b.ymin - pad - 30 / px << ' ' << w + 2 * pad << ' '
      << h + 2 * pad + 30 / px << "\">\n";
  const double lw = 1.0 / px;  // one pixel
  out << "<text x=\"" << b.xmin << "\" y=\"" << b.ymin - pad << "\" font-size=\"" << 13 * lw
      << "\" font-family=\"sans-serif\">" << title << ", cost " << cost << " m</text>\n";
  out << "<rect x=\"" << b.xmin << "\" y=\"" << b.ymin << "\" width=\"" << w << "\" height=\"" << h
      << "\" fill=\"#f8f8f0\" stroke=\"black\" stroke-width=\"" << lw << "\"/>\n";
  for (const auto& t : sc.forest.trees())
    out << "<circle cx=\"" << t.x << "\" cy=\"" << f.y(t.y) << "\" r=\"" << t.radius << "\" fill=\"#3a7d2c\"/>\n";
  // Roadmap or tree: straight segments between vertices (the edges themselves are curves).
  out << "<g stroke=\"#9aa\" stroke-width=\"" << 0.5 * lw << "\" opacity=\"0.6\">\n";
  std::size_t drawn = 0;
  for (unsigned i = 0; i < data.numVertices() && drawn < 20000; ++i) {
    std::vector<unsigned> to;
    data.getEdges(i, to);
    const auto a = gto::steer::DubinsCarSpace::pose(data.getVertex(i).getState());
    for (unsigned j : to) {
      const auto c = gto::steer::DubinsCarSpace::pose(data.getVertex(j).getState());
      out << "<line x1=\"" << a[0] << "\" y1=\"" << f.y(a[1]) << "\" x2=\"" << c[0] << "\" y2=\"" << f.y(c[1])
          << "\"/>\n";
      ++drawn;
    }
  }
  out << "</g>\n";
  if (!path.empty()) {
    out << "<polyline fill=\"none\" stroke=\"#1f4fd1\" stroke-width=\"" << 2.5 * lw << "\" points=\"";
    for (const auto& p : path) out << p.x << ',' << f.y(p.y) << ' ';
    out << "\"/>\n";
    // Headings: an arrow about every 5% of the path's duration.
    const double every = std::max(path.back().t / 20.0, 1e-9);
    double next = 0;
    for (const auto& p : path) {
      if (p.t + 1e-12 < next) continue;
      next += every;
      const double len = 0.02 * std::max(w, h);
      const double ex = p.x + len * std::cos(p.theta), ey = p.y + len * std::sin(p.theta);
      out << "<line x1=\"" << p.x << "\" y1=\"" << f.y(p.y) << "\" x2=\"" << ex << "\" y2=\"" << f.y(ey)
          << "\" stroke=\"#d12f1f\" stroke-width=\"" << 1.5 * lw << "\"/>\n";
    }
  }
  for (const auto* pose : {&sc.start, &sc.goal})
    out << "<circle cx=\"" << (*pose)[0] << "\" cy=\"" << f.y((*pose)[1]) << "\" r=\"" << 4 * lw
        << "\" fill=\"none\" stroke=\"black\" stroke-width=\"" << 1.5 * lw << "\"/>\n";
  out << "</svg>\n";
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenarioFile, planner = "batch-prm", backend = "auto", svg = "forest_dubins.svg",
                            json = "forest_dubins.json", saveScenario;
  double time = 1.0, size = 100, rho = 5;
  int trees = 150, intervals = 16;
  std::string precision = "float";
  std::vector<std::string> params;
  std::uint64_t seed = 1;
  bool quiet = false, noWarmUp = false;
  po::options_description desc(
      "forest_dubins: plan a Dubins car (forward only, turning radius rho) through a forest of trees with a\n"
      "batch planner whose edges are optimized, certified trajectories (GPU when available, else all CPU\n"
      "cores). Default problem: a generated 100 m x 100 m forest of 150 trees, rho = 5 m, from one corner to\n"
      "the other.\n\nOptions");
  desc.add_options()("help,h", "print this help and exit")
      ("scenario", po::value(&scenarioFile), "JSON scenario file (format: include/gto/env/scenario.h); default: generated")
      ("seed", po::value(&seed)->default_value(seed), "seed of the generated forest and of the planner's sampling")
      ("trees", po::value(&trees)->default_value(trees), "trees in the generated forest")
      ("size", po::value(&size)->default_value(size), "side of the generated square forest [m]")
      ("rho", po::value(&rho)->default_value(rho), "minimum turning radius of the generated scenario [m]")
      ("planner", po::value(&planner)->default_value(planner), "batch-prm (BatchPRMstar) | batch-rrtstar (BatchRRTstar)")
      ("backend", po::value(&backend)->default_value(backend), "auto | cuda | parallel | serial")
      ("time", po::value(&time)->default_value(time), "planning time [s]")
      ("intervals,n", po::value(&intervals)->default_value(intervals), "collocation intervals per edge")
      ("precision", po::value(&precision)->default_value(precision), "the solver's arithmetic: float | double (float: costs agree with double to 1e-5 relative on the "
       "default forest, at 1.2-1.8x the speed on the GPU; docs/benchmarks.md)")
      ("param", po::value(&params)->composing(),
       "NAME=VALUE: set a parameter of the planner (repeatable), e.g. initial_samples=50; the names are "
       "in planners/batch_prm.h and batch_rrtstar.h")
      ("rounds", "print the planner's rounds at the end (BatchPRMstar: samples, edges, steering time)")
      ("svg", po::value(&svg)->default_value(svg), "SVG picture to write ('' for none)")
      ("json", po::value(&json)->default_value(json), "JSON result to write ('' for none)")
      ("save-scenario", po::value(&saveScenario), "also write the scenario used as JSON")
      ("quiet,q", po::bool_switch(&quiet), "no progress lines")
      ("no-warm-up", po::bool_switch(&noWarmUp), "skip the warm-up before the clock starts (measures what the "
       "first GPU call costs the first round)");
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, desc), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    std::cerr << "forest_dubins: " << e.what() << "\n(see --help)\n";
    return 2;
  }
  if (vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  try {
    if (!(time > 0) || !std::isfinite(time)) throw UsageError{"--time must be positive"};
    if (planner != "batch-prm" && planner != "batch-rrtstar")
      throw UsageError{"unknown planner '" + planner + "' (batch-prm, batch-rrtstar)"};
    if (trees < 0) throw UsageError{"--trees must be >= 0"};
    if (precision != "double" && precision != "float") throw UsageError{"--precision must be double or float"};
    if (!(size > 0) || !(rho > 0)) throw UsageError{"--size and --rho must be positive"};
    ompl::msg::setLogLevel(quiet ? ompl::msg::LOG_WARN : ompl::msg::LOG_INFO);
    ompl::RNG::setSeed(seed == 0 ? 1 : static_cast<std::uint_fast32_t>(seed));

    const gto::env::Scenario sc =
        scenarioFile.empty() ? gto::env::cornerToCornerScenario(size, trees, rho, seed) : gto::env::loadScenario(scenarioFile);
    if (!saveScenario.empty()) gto::env::saveScenario(sc, saveScenario);
    const gto::env::Rect& b = sc.forest.bounds();

    // The car's state space, validity by point clearance, the problem.
    auto space = std::make_shared<gto::steer::DubinsCarSpace>(sc.rho, sc.speed);
    ob::RealVectorBounds bounds(2);
    bounds.setLow(0, b.xmin);
    bounds.setLow(1, b.ymin);
    bounds.setHigh(0, b.xmax);
    bounds.setHigh(1, b.ymax);
    space->setBounds(bounds);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    const gto::env::Forest2D& forest = sc.forest;
    const double margin = sc.margin;
    si->setStateValidityChecker([&forest, margin](const ob::State* s) {
      const auto p = gto::steer::DubinsCarSpace::pose(s);
      return forest.clearance(p[0], p[1]) >= margin;
    });
    si->setup();
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::ScopedState<> start(space), goal(space);
    gto::steer::setSe2Pose(*space, start.get(), sc.start);
    gto::steer::setSe2Pose(*space, goal.get(), sc.goal);
    pdef->setStartAndGoalStates(start, goal);
    pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));

    gto::steer::BatchSteerConfig cfg;
    cfg.backend = backend;
    cfg.solve.intervals = intervals;
    cfg.solve.starts = 0;  // the analytic Dubins path as the only initial guess
    cfg.solve.dubinsWarmStart = true;
    cfg.solve.precision = precision == "float" ? gto::Precision::kFloat : gto::Precision::kDouble;
    cfg.car = {sc.speed, sc.rho};
    cfg.forest = &sc.forest;
    cfg.margin = sc.margin;
    auto steer = std::make_shared<gto::steer::BatchSteer>(cfg);
    std::printf("scenario: %s (%zu trees, %.0f x %.0f m, rho %.2f m)\n", sc.name.empty() ? scenarioFile.c_str() : sc.name.c_str(),
                sc.forest.trees().size(), b.xmax - b.xmin, b.ymax - b.ymin, sc.rho);
    std::printf("backend: %s%s\n", steer->backendNote().c_str(),
                std::string(steer->backendName()) == "cuda" ? "" : " (no GPU in use: planning on the CPU)");

    // One-time costs (GPU kernels loaded, buffers sized) before the clock starts, as in
    // bench_planners: the time to the first solution is the planner's.
    const auto warm0 = std::chrono::steady_clock::now();
    if (!noWarmUp) steer->warmUp();
    const double warmUpMs = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - warm0).count();

    ob::PlannerPtr p;
    gto::planners::BatchPRMstar* prm = nullptr;
    gto::planners::BatchRRTstar* rrt = nullptr;
    if (planner == "batch-prm") {
      auto q = std::make_shared<gto::planners::BatchPRMstar>(si, steer);
      prm = q.get();
      p = q;
    } else {
      auto q = std::make_shared<gto::planners::BatchRRTstar>(si, steer);
      rrt = q.get();
      p = q;
    }
    for (const std::string& kv : params) {
      const std::size_t eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) throw UsageError{"--param wants NAME=VALUE, not '" + kv + "'"};
      const std::string name = kv.substr(0, eq);
      if (!p->params().hasParam(name)) throw UsageError{p->getName() + " has no parameter '" + name + "'"};
      if (!p->params().setParam(name, kv.substr(eq + 1)))
        throw UsageError{"cannot set " + p->getName() + "'s " + name + " to '" + kv.substr(eq + 1) + "'"};
    }
    p->setProblemDefinition(pdef);
    p->setup();
    auto bestCost = [&] { return prm != nullptr ? prm->bestCost() : rrt->bestCost(); };

    // Plan in growing slices so that progress can be reported without touching the planner's
    // loop. The time to the first solution is the planner's own report of it (a slice ends
    // only with the round that is running then, so its end can be a round late).
    const auto t0 = Clock::now();
    double firstSolution = -1, slice = 0.005;
    pdef->setIntermediateSolutionCallback([&](const ob::Planner*, const std::vector<const ob::State*>&, const ob::Cost&) {
      if (firstSolution < 0) firstSolution = secondsSince(t0);
    });
    while (secondsSince(t0) < time) {
      const double left = time - secondsSince(t0);
      p->solve(ob::timedPlannerTerminationCondition(std::min(slice, left)));
      const double now = secondsSince(t0), c = bestCost();
      if (firstSolution < 0 && std::isfinite(c)) firstSolution = now;  // a planner that does not report
      if (!quiet) {
        const gto::steer::SteerStats st = steer->stats();
        std::printf("  %8.3f s  best cost %10.3f m  edges solved %8llu  certified %8llu\n", now, c,
                    static_cast<unsigned long long>(st.solved), static_cast<unsigned long long>(st.certified));
      }
      // Short slices until the first solution, so that its time is that of the round's end.
      if (firstSolution >= 0) slice = std::min(2 * slice, 0.25);
    }
    const double total = secondsSince(t0);
    const gto::steer::SteerStats st = steer->stats();
    const double lower = gto::dubinsShortestPath(gto::Vector<double, 3>(sc.start[0], sc.start[1], sc.start[2]),
                                                 gto::Vector<double, 3>(sc.goal[0], sc.goal[1], sc.goal[2]), sc.rho)
                             .length();

    ob::PlannerData data(si);
    p->getPlannerData(data);
    std::vector<PathPoint> pts;
    double minClear = std::numeric_limits<double>::infinity();
    const bool solved = pdef->hasExactSolution();
    std::vector<gto::Trajectory> edges;
    std::size_t pathStates = 0;
    if (solved) {
      const auto* path = pdef->getSolutionPath()->as<ompl::geometric::PathGeometric>();
      pathStates = path->getStateCount();
      // Independent re-check of the returned states: clearance, here, not the planner's.
      for (std::size_t i = 0; i < pathStates; ++i) {
        const gto::steer::Pose q = gto::steer::DubinsCarSpace::pose(path->getState(i));
        minClear = std::min(minClear, sc.forest.clearance(q[0], q[1]));
      }
      edges = prm != nullptr ? prm->bestTrajectories() : rrt->bestTrajectories();
      pts = trajectoryPoints(edges, 0.02 * sc.rho / sc.speed);
    }
    std::printf("\nsummary\n");
    std::printf("  planner                  %s, %s backend, N = %d, %s\n", p->getName().c_str(), steer->backendName(),
                intervals, precision.c_str());
    if (firstSolution >= 0)
      std::printf("  first solution           by %.1f ms\n", 1e3 * firstSolution);
    else
      std::printf("  first solution           none in %.2f s\n", total);
    std::printf("  final cost               %.3f m (analytic Dubins without trees: %.3f m)\n", bestCost(), lower);
    std::printf("  edges solved             %llu (%llu certified, %llu from the cache)\n",
                static_cast<unsigned long long>(st.solved), static_cast<unsigned long long>(st.certified),
                static_cast<unsigned long long>(st.cacheHits));
    std::printf("  steering                 %.0f edges/s (%.3f s in the backend, %.3f s in clearance checks, %.3f s of "
                "them on the device)\n",
                st.solveSeconds > 0 ? double(st.solved) / st.solveSeconds : 0.0, st.solveSeconds, st.checkSeconds,
                st.checkDeviceSeconds);
    if (noWarmUp)
      std::printf("  planning time            %.3f s (no warm-up: the first round paid the one-time costs)\n", total);
    else
      std::printf("  planning time            %.3f s (after a warm-up of %.1f ms, not counted)\n", total, warmUpMs);
    if (solved)
      std::printf("  path re-checked          %zu states, minimum clearance %.3f m (margin %.3f m): %s\n", pathStates,
                  minClear, sc.margin, minClear >= sc.margin ? "ok" : "COLLISION");

    if (vm.count("rounds") && prm != nullptr) {
      std::printf("\nrounds (BatchPRMstar; informed: sampled in the informed set of the cost before the round;\n"
                  "  path: samples drawn near the best path; check ms: the dense clearance checks of the round's\n"
                  "  edges, device ms: their time on the device, upload and download included)\n"
                  "  %5s %8s %7s %6s %8s %10s %8s %10s %9s %9s %9s %9s %9s %9s %9s %12s\n", "round", "informed", "samples",
                  "path", "vertices", "candidates", "pruned", "certified", "sample ms", "steer ms", "solve ms", "check ms",
                  "device ms", "search ms", "round ms", "best cost m");
      std::size_t r = 0;
      for (const gto::planners::PrmRound& rd : prm->rounds())
        std::printf("  %5zu %8s %7zu %6zu %8zu %10zu %8zu %10zu %9.2f %9.2f %9.2f %9.2f %9.2f %9.2f %9.2f %12.3f\n", r++,
                    rd.informed ? "yes" : "no", rd.samples, rd.pathSamples, rd.vertices, rd.candidateEdges, rd.pruned,
                    rd.certifiedEdges, 1e3 * rd.sampleSeconds, 1e3 * rd.steerSeconds, 1e3 * rd.solveSeconds,
                    1e3 * rd.checkSeconds, 1e3 * rd.checkDeviceSeconds, 1e3 * rd.searchSeconds, 1e3 * rd.seconds,
                    rd.bestCost);
    }

    const std::string title = p->getName() + " on " + steer->backendName();
    if (!svg.empty()) {
      writeSvg(svg, sc, data, pts, bestCost(), title);
      std::printf("  wrote                    %s\n", svg.c_str());
    }
    if (!json.empty()) {
      nlohmann::json j;
      j["scenario"] = sc.name.empty() ? scenarioFile : sc.name;
      j["planner"] = p->getName();
      j["backend"] = steer->backendName();
      j["backend_note"] = steer->backendNote();
      j["intervals"] = intervals;
      j["precision"] = precision;
      j["time_s"] = total;
      j["first_solution_s"] = firstSolution >= 0 ? nlohmann::json(firstSolution) : nlohmann::json();
      j["cost_m"] = std::isfinite(bestCost()) ? nlohmann::json(bestCost()) : nlohmann::json();
      j["dubins_lower_bound_m"] = lower;
      j["edges_solved"] = st.solved;
      j["edges_certified"] = st.certified;
      j["min_clearance_m"] = solved ? nlohmann::json(minClear) : nlohmann::json();
      nlohmann::json path = nlohmann::json::array();
      for (const auto& q : pts) path.push_back({{"x", q.x}, {"y", q.y}, {"theta", q.theta}, {"t", q.t}, {"u", q.u}});
      j["path"] = path;
      // The exact optimized trajectories, edge by edge: knots (x, y, theta, u) and their times.
      nlohmann::json ej = nlohmann::json::array();
      for (const gto::Trajectory& tr : edges) {
        nlohmann::json knots = nlohmann::json::array();
        for (std::size_t k = 0; k < tr.states.size(); ++k)
          knots.push_back({{"x", tr.states[k][0]}, {"y", tr.states[k][1]}, {"theta", tr.states[k][2]},
                           {"u", tr.controls[k]}, {"t", tr.times[k]}});
        ej.push_back({{"duration_s", tr.times.back()}, {"speed", tr.speed}, {"knots", knots}});
      }
      j["edges"] = ej;
      std::ofstream(json) << j.dump(1) << "\n";
      std::printf("  wrote                    %s\n", json.c_str());
    }
    if (!solved) return 1;
    return minClear >= sc.margin ? 0 : 3;
  } catch (const UsageError& e) {
    std::cerr << "forest_dubins: " << e.what << "\n(see --help)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "forest_dubins: " << e.what() << "\n";
    return 2;
  }
}
