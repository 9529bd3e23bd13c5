/// @file
/// phase_census: where the block solver's work goes, phase by phase, without a GPU.
///
/// Runs the Dubins block solver (the kernel's algorithm) on the CPU block runner for random
/// edges from their analytic Dubins warm start, with an executor that counts, for every phase
/// site of the solver (each lambda passed to forEach or reduce is one site): calls per Newton
/// iteration, items per call, rounds per call (ceil(items / threads): the passes a block of
/// that many threads makes, each ending in a barrier), the share of lanes those rounds use,
/// and the CPU time per item (scalar code, a proxy for the work of one item on a GPU lane);
/// for the reductions, the dependent combining steps of their folds (a serial chain on a GPU).
/// It tells which phases a kernel redesign must shrink and how many lanes idle in each.
#include <cxxabi.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <typeinfo>
#include <utility>
#include <vector>

#include <boost/program_options.hpp>

#include "gto/colloc/dubins_block_solver.h"
#include "gto/colloc/dubins_edge.h"
#include "gto/colloc/dubins_solver.h"

namespace {

namespace po = boost::program_options;
using Clock = std::chrono::steady_clock;

/// What the census keeps of one phase site.
struct Site {
  bool reduce = false;
  long calls = 0, items = 0, rounds = 0;
  long foldSteps = 0, chainSteps = 0;  ///< reductions: the tree's dependent combines, a chain's
  double ns = 0;
};

/// The CPU block runner, counting and timing each phase by the type of its lambda.
class CensusExec : public gto::CpuBlockExec {
 public:
  CensusExec(int threads, std::map<std::string, Site>* sites) : CpuBlockExec(threads), sites_(sites) {}

  template <typename F>
  void forEach(int count, F&& f) const {
    Site& s = enter<F>(count, false);
    const auto t0 = Clock::now();
    CpuBlockExec::forEach(count, f);
    s.ns += std::chrono::duration<double, std::nano>(Clock::now() - t0).count();
  }

  template <typename T, int W, typename Item, typename Comb>
  gto::Vector<T, W> reduce(int count, const gto::Vector<T, W>& init, T* partial, Item&& item,
                           Comb&& comb GTO_PHASE_SITE_PARAM) const {
    Site& s = enter<Item>(count, true);
    const auto t0 = Clock::now();
    const gto::Vector<T, W> r = CpuBlockExec::reduce(count, init, partial, item, comb);
    s.ns += std::chrono::duration<double, std::nano>(Clock::now() - t0).count();
    return r;
  }

 private:
  template <typename F>
  Site& enter(int count, bool isReduce) const {
    Site& s = (*sites_)[typeid(F).name()];
    s.reduce = isReduce;
    ++s.calls;
    s.items += count;
    s.rounds += (count + threads() - 1) / threads();
    if (isReduce) {
      // The partials' fold (CpuBlockExec::foldPartials): one combine per stride of the tree;
      // the thread-order chain it replaced took used - 1.
      const int used = count < threads() ? count : threads();
      for (int st = 1; st < used; st *= 2) ++s.foldSteps;
      s.chainSteps += used - 1;
    }
    return s;
  }
  std::map<std::string, Site>* sites_;
};

/// "gto::DubinsBlockSolver<float, CensusExec>::factor()::{lambda(int)#2}" -> "factor #2".
std::string siteName(const std::string& mangled) {
  int st = 0;
  std::unique_ptr<char, void (*)(void*)> d(abi::__cxa_demangle(mangled.c_str(), nullptr, nullptr, &st), std::free);
  std::string s = st == 0 && d ? std::string(d.get()) : mangled;
  const std::size_t cls = s.find(">::");
  if (cls != std::string::npos) s = s.substr(cls + 3);
  const std::size_t paren = s.find('(');
  const std::size_t hash = s.rfind('#');
  if (paren != std::string::npos && hash != std::string::npos)
    s = s.substr(0, paren) + " #" + s.substr(hash + 1, s.find('}', hash) - hash - 1);
  return s;
}

template <typename T>
int run(int n, int edges, int threadsArg, unsigned seed) {
  gto::SolveOptions opt;
  opt.intervals = n;
  opt.starts = 0;
  opt.dubinsWarmStart = true;
  opt.precision = sizeof(T) == sizeof(float) ? gto::Precision::kFloat : gto::Precision::kDouble;
  const gto::DubinsBlockOptions<T> bopt = gto::dubinsBlockOptions<T>(opt);
  const int threads = threadsArg > 0 ? threadsArg : gto::dubinsBlockThreads(n);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pos(-20.0, 20.0), ang(-3.14159, 3.14159);
  gto::DubinsCar car;
  car.rho = 5.0;
  const std::size_t bytes = gto::DubinsBlockWork<T>::layout(nullptr, n, threads, bopt.filterCap, nullptr);
  std::vector<unsigned char> buf(bytes + 16);
  unsigned char* base = buf.data() + (16 - reinterpret_cast<std::uintptr_t>(buf.data()) % 16) % 16;
  std::map<std::string, Site> sites;
  long iterations = 0;
  int converged = 0;
  for (int e = 0; e < edges; ++e) {
    gto::EdgeQuery q;
    q.start = {pos(rng), pos(rng), ang(rng)};
    q.goal = {pos(rng), pos(rng), ang(rng)};
    gto::DubinsNlp<T> nlp;
    gto::DubinsPoint<T> x;
    gto::buildEdgeStart(q, car, opt, 0, &nlp, &x);
    gto::DubinsBlockWork<T> wk;
    gto::DubinsBlockWork<T>::layout(base, n, threads, bopt.filterCap, &wk);
    for (int k = 0; k <= n; ++k) wk.w[k] = x.w[k];
    const gto::DubinsBlockProblem<T> prob = gto::dubinsBlockProblem(nlp);  // uniform mesh
    const CensusExec ex(threads, &sites);
    gto::DubinsBlockSolver<T, CensusExec> solver(ex, prob, bopt, wk);
    const gto::DubinsBlockResult<T> res = solver.solve(x.h);
    iterations += res.iterations;
    converged += res.status == gto::EdgeStatus::kConverged ? 1 : 0;
  }
  if (iterations == 0) {
    std::fprintf(stderr, "phase_census: no Newton iteration was made\n");
    return 1;
  }
  std::vector<std::pair<std::string, Site>> v(sites.begin(), sites.end());
  std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.second.ns > b.second.ns; });
  double ns = 0, rounds = 0, items = 0, reductions = 0, folds = 0, chains = 0;
  for (const auto& p : v) {
    ns += p.second.ns;
    rounds += double(p.second.rounds);
    items += double(p.second.items);
    if (p.second.reduce) reductions += double(p.second.calls);
    folds += double(p.second.foldSteps);
    chains += double(p.second.chainSteps);
  }
  const double it = double(iterations);
  std::printf("N = %d, %d threads, %s, %d edges (%d converged), %.2f Newton iterations an edge\n", n, threads,
              sizeof(T) == sizeof(float) ? "float" : "double", edges, converged, it / edges);
  std::printf("%-26s %-6s %9s %9s %9s %6s %7s %9s\n", "phase", "kind", "calls/it", "items", "rounds", "lanes",
              "time", "ns/item");
  for (const auto& p : v) {
    const Site& s = p.second;
    std::printf("%-26s %-6s %9.2f %9.1f %9.2f %5.0f%% %6.1f%% %9.1f\n", siteName(p.first).c_str(),
                s.reduce ? "reduce" : "each", double(s.calls) / it, double(s.items) / double(s.calls),
                double(s.rounds) / double(s.calls), 100.0 * double(s.items) / (double(s.rounds) * threads),
                100.0 * s.ns / ns, s.ns / double(s.items));
  }
  std::printf("per iteration: %.1f rounds (barriers), lanes used %.0f%%, %.1f us of CPU time\n", rounds / it,
              100.0 * items / (rounds * threads), ns / it / 1000.0);
  std::printf("reductions: %.1f per iteration, %.1f dependent combining steps in their folds (pairwise tree; "
              "a thread-order chain: %.1f)\n",
              reductions / it, folds / it, chains / it);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int n = 32, edges = 200, threads = 0;
  unsigned seed = 5;
  std::string precision = "float";
  po::options_description desc(
      "phase_census: the Dubins block solver's phases on the CPU block runner (calls, items, rounds of a "
      "block, lanes used, time per item)\nOptions");
  desc.add_options()("help,h", "print this help and exit")(
      "intervals,n", po::value(&n)->default_value(n), "collocation intervals N (2..4096)")(
      "edges", po::value(&edges)->default_value(edges), "random edges (rho 5 m, 40 m x 40 m), warm start only")(
      "threads", po::value(&threads)->default_value(threads), "block threads (0: the kernel's choice for N)")(
      "precision", po::value(&precision)->default_value(precision), "float | double")(
      "seed", po::value(&seed)->default_value(seed), "random seed of the edges");
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, desc), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    std::fprintf(stderr, "phase_census: %s\n", e.what());
    return 2;
  }
  if (vm.count("help") != 0u) {
    std::printf("%s", (std::ostringstream() << desc).str().c_str());
    return 0;
  }
  if (n < 2 || n > gto::kMaxIntervals) {
    std::fprintf(stderr, "phase_census: intervals = %d: must be in 2..%d\n", n, gto::kMaxIntervals);
    return 2;
  }
  if (edges < 1) {
    std::fprintf(stderr, "phase_census: --edges must be at least 1\n");
    return 2;
  }
  if (threads != 0 && (threads < 1 || threads > 1024)) {
    std::fprintf(stderr, "phase_census: --threads must be 0 or in 1..1024\n");
    return 2;
  }
  if (precision == "float") return run<float>(n, edges, threads, seed);
  if (precision == "double") return run<double>(n, edges, threads, seed);
  std::fprintf(stderr, "phase_census: unknown precision '%s' (float | double)\n", precision.c_str());
  return 2;
}
