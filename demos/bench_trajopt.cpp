/// @file
/// bench_trajopt: time of the batched Dubins collocation solver per backend, after the
/// seed's three figures: (1) one pair, runtime vs N; (2) ten pairs, average runtime vs N;
/// (3) N = 200, runtime vs batch size. Also edges/s, Newton iterations per start, and the
/// share of edges that converged; end-to-end latency percentiles of solve() on one batch
/// (--latency-reps); for the CUDA backend the kernel's shape, registers and local memory.
/// Wall-clock times of whole solve() calls (steady clock), after one warm-up solve per
/// configuration; medians over --reps repetitions. Freeing a batch's results is the caller's
/// and is timed apart ("free"; until 2026-12-23 it was inside the figures).
/// Pairs are seeded random (separation 0.5..20 rho, uniform headings), the same for every
/// backend. FLOP rates: each configuration's floating-point work is counted by running its
/// batch (up to --flop-sample edges of it) through the solver in counting arithmetic
/// (gto::countDubinsFlops: the kernel's algorithm, the same iterations), as FLOPs per Newton
/// iteration times the iterations the timed backend made, over the median time; exact where
/// the sample is the whole batch ("~" after a rate marks an estimate). Not for Ipopt, whose
/// arithmetic is its own.
/// Exit status: 0 ok, 2 bad usage.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>

#include "backend_factory.h"
#include "gto/colloc/backend.h"
#include "gto/colloc/dubins_edge.h"

namespace {

namespace po = boost::program_options;
using Clock = std::chrono::steady_clock;

struct UsageError {
  std::string message;
};

/// Comma-separated integers in lo..hi; "none" is the empty list (that figure is skipped).
std::vector<int> parseList(const std::string& s, const char* what, int lo, int hi) {
  std::vector<int> out;
  if (s == "none") return out;
  std::stringstream in(s);
  std::string tok;
  while (std::getline(in, tok, ',')) {
    char* end = nullptr;
    const long v = std::strtol(tok.c_str(), &end, 10);
    if (tok.empty() || *end != '\0' || v < lo || v > hi)
      throw UsageError{std::string("bad ") + what + " '" + tok + "': expected integers in " + std::to_string(lo) +
                       ".." + std::to_string(hi)};
    out.push_back(static_cast<int>(v));
  }
  if (out.empty()) throw UsageError{std::string("empty ") + what + " list (\"none\" skips the figure)"};
  return out;
}

std::vector<std::string> parseNames(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string tok;
  while (std::getline(in, tok, ',')) out.push_back(tok);
  return out;
}

std::vector<gto::EdgeQuery> randomPairs(std::size_t count, unsigned seed, double rho) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<gto::EdgeQuery> qs(count);
  for (auto& q : qs) {
    const double r = rho * (0.5 + 19.5 * U(rng)), a = 2 * M_PI * U(rng);
    q.start = {100 * U(rng), 100 * U(rng), 2 * M_PI * U(rng) - M_PI};
    q.goal = {q.start[0] + r * std::cos(a), q.start[1] + r * std::sin(a), 2 * M_PI * U(rng) - M_PI};
  }
  return qs;
}

std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// One measured configuration.
struct Row {
  std::string figure, backend;
  int intervals = 0;
  std::size_t batch = 0;
  double medianSeconds = 0, minSeconds = 0, maxSeconds = 0;
  double itersPerStart = 0, convergedShare = 0;
  double packMs = -1, gpuMs = -1, unpackMs = -1;  // CUDA backend: last solve's parts
  double waitMs = -1, totalMs = -1;                // CUDA backend: host blocked; the whole call
  double freeMs = 0;  // median time to free a batch's results (not in medianSeconds)
  long long iterations = 0;  // Newton iterations of every start of the batch
  double flops = -1;         // floating-point work of one solve() of the batch (< 0: not counted)
  bool flopsExact = false;   // counted on the whole batch, not estimated from a sample
};

/// The counted work of a batch's first edges at one N (see the file comment).
struct Census {
  int intervals = 0;
  std::size_t edges = 0;
  gto::FlopCounts counts;
  long long iterations = 0;
  double seconds = 0;  // the counting run's wall-clock time (not a benchmark)
  double perIteration() const { return iterations > 0 ? double(counts.flops()) / double(iterations) : 0.0; }
};

Row measure(gto::SteerBackend& be, const std::vector<gto::EdgeQuery>& qs, const std::vector<gto::DubinsCar>& cars,
            gto::SolveOptions opt, int reps, const std::string& figure) {
  Row row;
  row.figure = figure;
  row.backend = be.name();
  row.intervals = opt.intervals;
  row.batch = qs.size();
  be.solve(qs, cars, opt);  // warm-up: pools, allocations, caches
  // solve() alone is timed; freeing the previous call's results (the caller's, and at 10^5
  // edges some tens of milliseconds: 3 vectors an edge, allocated by the unpacking threads)
  // is timed apart.
  std::vector<double> t, tFree;
  std::vector<gto::EdgeResult> res;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = Clock::now();
    std::vector<gto::EdgeResult> out = be.solve(qs, cars, opt);
    t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    const auto t1 = Clock::now();
    res = std::move(out);
    tFree.push_back(std::chrono::duration<double>(Clock::now() - t1).count());
  }
  row.freeMs = 1e3 * median(tFree);
#ifdef GTO_HAVE_CUDA_BACKEND
  if (auto* cu = dynamic_cast<gto::CudaBackend*>(&be)) {
    const gto::CudaSolveTimings ct = cu->lastTimings();
    row.packMs = ct.packMs;
    row.gpuMs = ct.gpuMs;
    row.unpackMs = ct.unpackMs;
    row.waitMs = ct.waitMs;
    row.totalMs = ct.totalMs;
  }
#endif
  row.medianSeconds = median(t);
  row.minSeconds = *std::min_element(t.begin(), t.end());
  row.maxSeconds = *std::max_element(t.begin(), t.end());
  long long iters = 0, starts = 0, conv = 0;
  for (std::size_t i = 0; i < res.size(); ++i) {
    iters += res[i].totalIterations;
    starts += gto::edgeStartCount(qs[i], opt);  // the solvers' own count
    conv += res[i].status == gto::EdgeStatus::kConverged;
  }
  row.iterations = iters;
  row.itersPerStart = starts ? double(iters) / double(starts) : 0.0;
  row.convergedShare = res.empty() ? 0.0 : double(conv) / double(res.size());
  return row;
}

/// End-to-end latency of solve() calls (host -> device -> host for the GPU) on one batch.
struct Latency {
  std::string backend;
  int intervals = 0;
  std::size_t batch = 0;
  int reps = 0;
  double p50 = 0, p90 = 0, p99 = 0, max = 0;  // seconds
};

Latency measureLatency(gto::SteerBackend& be, const std::vector<gto::EdgeQuery>& qs,
                       const std::vector<gto::DubinsCar>& cars, const gto::SolveOptions& opt, int reps) {
  Latency l;
  l.backend = be.name();
  l.intervals = opt.intervals;
  l.batch = qs.size();
  l.reps = reps;
  be.solve(qs, cars, opt);
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = Clock::now();
    const std::vector<gto::EdgeResult> res = be.solve(qs, cars, opt);
    t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }  // the results are freed outside the timing, as in measure()
  std::sort(t.begin(), t.end());
  auto pct = [&](double p) { return t[std::min(t.size() - 1, std::size_t(p * double(t.size() - 1) + 0.5))]; };
  l.p50 = pct(0.5);
  l.p90 = pct(0.9);
  l.p99 = pct(0.99);
  l.max = t.back();
  return l;
}

}  // namespace

int main(int argc, char** argv) try {
  std::string ns = "8,16,32,64,128,256,512,1024", batches = "1,10,100,1000", backends = "serial,parallel";
  std::string json, label, precision = "double";
  int reps = 5, starts = gto::kMaxStarts, batchN = 200, pairsFig2 = 10;
  bool dubinsWarm = false;
  int latencyBatch = 1000, latencyN = 32, latencyReps = 0, cudaThreads = 0;
  bool cudaGlobalWork = false;
  std::size_t cudaChunkStarts = 0, flopSample = 1000;
  unsigned seed = 1, threads = 0;
  po::options_description desc(
      "bench_trajopt: runtime of the batched Dubins collocation solver per backend (the seed's figures 1-3).\n"
      "Options");
  desc.add_options()
      ("help,h", "print this help and exit")
      ("backends", po::value(&backends)->default_value(backends),
       ("comma-separated backends (this build: " + gto::demo::availableBackends() + ")").c_str())
      ("intervals", po::value(&ns)->default_value(ns), "N values of figures 1 and 2 (none: skip them)")
      ("batch-sizes", po::value(&batches)->default_value(batches), "batch sizes of figure 3 (none: skip it)")
      ("batch-intervals", po::value(&batchN)->default_value(batchN), "N of figure 3")
      ("pairs", po::value(&pairsFig2)->default_value(pairsFig2), "pairs of figure 2")
      ("starts,k", po::value(&starts)->default_value(starts), "generic initial guesses per edge (0: with --dubins-warm-start only)")
      ("dubins-warm-start", po::bool_switch(&dubinsWarm), "add the analytic Dubins path as a start (with -k 0 the only one)")
      ("precision", po::value(&precision)->default_value(precision), "double | float")
      ("reps", po::value(&reps)->default_value(reps), "timed repetitions per configuration (median reported)")
      ("seed", po::value(&seed)->default_value(seed), "seed of the random pairs")
      ("threads", po::value(&threads)->default_value(0), "threads of the parallel backend (0: all cores)")
      ("latency-reps", po::value(&latencyReps)->default_value(latencyReps),
       "solve() calls timed for the latency percentiles (0: no latency run)")
      ("latency-batch", po::value(&latencyBatch)->default_value(latencyBatch), "batch size of the latency run")
      ("latency-intervals", po::value(&latencyN)->default_value(latencyN), "N of the latency run")
      ("cuda-threads", po::value(&cudaThreads)->default_value(cudaThreads),
       "threads per block of the cuda backend (0: its default; tuning only)")
      ("cuda-chunk-starts", po::value(&cudaChunkStarts)->default_value(cudaChunkStarts),
       "starts per chunk of the cuda backend's pipeline (0: its default, about a wave; tuning only)")
      ("cuda-global-workspace", po::bool_switch(&cudaGlobalWork),
       "the cuda backend's solver workspace in global memory even where it fits in shared memory (tuning only)")
      ("flop-sample", po::value(&flopSample)->default_value(flopSample),
       "edges of a batch whose floating-point work is counted for the FLOP rates (0: none)")
      ("json", po::value(&json), "write results to this JSON file")
      ("label", po::value(&label), "free text stored in the JSON (e.g. the commit)");
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, desc), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    std::cerr << "bench_trajopt: " << e.what() << "\n(see --help)\n";
    return 2;
  }
  if (vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  try {
    const auto nList = parseList(ns, "interval count", 2, gto::kMaxIntervals);
    const auto bList = parseList(batches, "batch size", 1, 100000000);
    if (reps < 1) throw UsageError{"--reps must be at least 1"};
    if (pairsFig2 < 1) throw UsageError{"--pairs must be at least 1"};
    if (latencyReps < 0 || latencyBatch < 1 || latencyN < 2 || latencyN > gto::kMaxIntervals)
      throw UsageError{"--latency-reps >= 0, --latency-batch >= 1 and --latency-intervals in 2..4096 needed"};
    if (precision != "double" && precision != "float") throw UsageError{"--precision must be double or float"};
    gto::SolveOptions opt;
    opt.starts = starts;
    opt.dubinsWarmStart = dubinsWarm;
    opt.intervals = batchN;
    opt.precision = precision == "float" ? gto::Precision::kFloat : gto::Precision::kDouble;
    try {
      gto::validateSolveOptions(opt);
    } catch (const std::invalid_argument& e) {
      throw UsageError{e.what()};
    }
    std::vector<std::unique_ptr<gto::SteerBackend>> bes;
    for (const auto& name : parseNames(backends)) {
      try {
        bes.push_back(gto::demo::makeBackend(name, threads));
#ifdef GTO_HAVE_CUDA_BACKEND
        if (auto* cu = dynamic_cast<gto::CudaBackend*>(bes.back().get())) {
          cu->setBlockThreads(cudaThreads);
          cu->setGlobalWorkspace(cudaGlobalWork);
          cu->setChunkStarts(cudaChunkStarts);
        }
#endif
      } catch (const std::invalid_argument& e) {
        throw UsageError{e.what()};
      }
    }
    const std::vector<gto::DubinsCar> cars{{1.0, 1.0}};
    const int maxBatch = std::max(bList.empty() ? 1 : *std::max_element(bList.begin(), bList.end()), latencyBatch);
    const auto pool = randomPairs(std::max(maxBatch, pairsFig2), seed, 1.0);
    std::vector<Row> rows;
    std::vector<Latency> latencies;
    nlohmann::json kernels = nlohmann::json::array();
    std::string gpuName;
    // The counted work of the first edges of the pool at N (cached: the figures' batches are
    // prefixes of one pool, and every backend but Ipopt does the same work on them).
    std::vector<Census> censuses;
    auto censusFor = [&](int n, std::size_t batch) {
      const std::size_t m = std::min(batch, flopSample);
      for (const Census& c : censuses)
        if (c.intervals == n && c.edges == m) return c;
      gto::SolveOptions co = opt;
      co.intervals = n;
      const auto t0 = Clock::now();
      const gto::FlopCensus fc = gto::countDubinsFlops({pool.data(), m}, cars, co);
      Census c;
      c.intervals = n;
      c.edges = m;
      c.counts = fc.counts;
      c.iterations = fc.iterations;
      c.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      std::printf("flops    N %5d, %6zu edges: %.4g FLOPs (add %.3g mul %.3g fma %.3g div %.3g sqrt %.3g; %.3g special "
                  "functions) in %lld iterations: %.1f FLOP/iteration\n",
                  n, m, double(c.counts.flops()), double(c.counts.add), double(c.counts.mul), double(c.counts.fma),
                  double(c.counts.div), double(c.counts.sqrt), double(c.counts.special), c.iterations,
                  c.perIteration());
      censuses.push_back(c);
      return c;
    };
    std::printf("%-8s %-9s %6s %8s %12s %12s %10s %8s %6s %9s\n", "figure", "backend", "N", "batch", "median[s]",
                "per edge[ms]", "edges/s", "it/start", "conv", "GFLOP/s");
    auto report = [&](Row r) {
      if (flopSample > 0 && r.backend != "ipopt") {
        const Census c = censusFor(r.intervals, r.batch);
        r.flops = c.perIteration() * double(r.iterations);
        r.flopsExact = c.edges == r.batch && c.iterations == r.iterations;
        if (c.edges == r.batch && c.iterations != r.iterations)
          std::fprintf(stderr, "bench_trajopt: %s made %lld iterations at N = %d, batch %zu; the count %lld\n",
                       r.backend.c_str(), r.iterations, r.intervals, r.batch, c.iterations);
      }
      std::printf("%-8s %-9s %6d %8zu %12.6f %12.4f %10.1f %8.1f %6.3f", r.figure.c_str(), r.backend.c_str(),
                  r.intervals, r.batch, r.medianSeconds, 1e3 * r.medianSeconds / double(r.batch),
                  double(r.batch) / r.medianSeconds, r.itersPerStart, r.convergedShare);
      if (r.flops >= 0)
        std::printf(" %9.2f%s", 1e-9 * r.flops / r.medianSeconds, r.flopsExact ? "" : "~");
      else
        std::printf(" %9s", "-");
      if (r.gpuMs >= 0)
        std::printf("  pack %.2f gpu %.2f unpack %.2f wait %.2f total %.2f ms", r.packMs, r.gpuMs, r.unpackMs,
                    r.waitMs, r.totalMs);
      std::printf("  free %.2f ms", r.freeMs);
      std::printf("\n");
      std::fflush(stdout);
      rows.push_back(r);
    };
    for (auto& be : bes) {
      for (int n : nList) {
        opt.intervals = n;
        report(measure(*be, {pool.begin(), pool.begin() + 1}, cars, opt, reps, "1"));
        report(measure(*be, {pool.begin(), pool.begin() + pairsFig2}, cars, opt, reps, "2"));
      }
      opt.intervals = batchN;
      for (int b : bList) report(measure(*be, {pool.begin(), pool.begin() + b}, cars, opt, reps, "3"));
      if (latencyReps > 0) {
        gto::SolveOptions lo = opt;
        lo.intervals = latencyN;
        const Latency l = measureLatency(*be, {pool.begin(), pool.begin() + latencyBatch}, cars, lo, latencyReps);
        std::printf("latency  %-9s %6d %8zu  p50 %.3f ms  p90 %.3f ms  p99 %.3f ms  max %.3f ms (%d calls)\n",
                    l.backend.c_str(), l.intervals, l.batch, 1e3 * l.p50, 1e3 * l.p90, 1e3 * l.p99, 1e3 * l.max,
                    l.reps);
        latencies.push_back(l);
      }
#ifdef GTO_HAVE_CUDA_BACKEND
      if (auto* cu = dynamic_cast<gto::CudaBackend*>(be.get())) {
        gpuName = cu->deviceName();
        std::vector<int> kn = nList;
        kn.push_back(batchN);
        std::sort(kn.begin(), kn.end());
        kn.erase(std::unique(kn.begin(), kn.end()), kn.end());
        for (int n : kn) {
          gto::SolveOptions ko = opt;
          ko.intervals = n;
          const auto info = cu->kernelInfo(ko);
          std::printf("kernel   N %5d: %3d threads, %8zu B workspace (%s), %2d blocks/SM, %3d registers, %zu B local\n",
                      n, info.threads, info.workBytes, info.sharedWorkspace ? "shared" : "global", info.blocksPerSm,
                      info.registers, info.localBytes);
          kernels.push_back({{"intervals", n}, {"threads", info.threads}, {"workspace_bytes", info.workBytes},
                             {"shared_workspace", info.sharedWorkspace}, {"blocks_per_sm", info.blocksPerSm},
                             {"registers", info.registers}, {"local_bytes", info.localBytes}});
        }
      }
#endif
    }
    if (!json.empty()) {
      nlohmann::json j;
      const std::time_t now = std::time(nullptr);
      char date[32];
      std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
      j["date"] = date;
      j["label"] = label;
      j["cpu"] = cpuModel();
      j["hardware_threads"] = std::thread::hardware_concurrency();
      j["starts"] = starts;
      j["dubins_warm_start"] = dubinsWarm;
      j["precision"] = precision;
      j["reps"] = reps;
      j["seed"] = seed;
      j["gpu"] = gpuName;
      j["cuda_threads"] = cudaThreads;
      j["cuda_global_workspace"] = cudaGlobalWork;
      j["cuda_chunk_starts"] = cudaChunkStarts;
      j["kernels"] = kernels;
      j["flop_sample"] = flopSample;
      for (const Census& c : censuses)
        j["flop_census"].push_back({{"intervals", c.intervals}, {"edges", c.edges}, {"flops", c.counts.flops()},
                                    {"add", c.counts.add}, {"mul", c.counts.mul}, {"fma", c.counts.fma},
                                    {"div", c.counts.div}, {"sqrt", c.counts.sqrt}, {"special", c.counts.special},
                                    {"iterations", c.iterations}, {"flops_per_iteration", c.perIteration()},
                                    {"seconds", c.seconds}});
      for (const auto& l : latencies)
        j["latency"].push_back({{"backend", l.backend}, {"intervals", l.intervals}, {"batch", l.batch},
                                {"calls", l.reps}, {"p50_s", l.p50}, {"p90_s", l.p90}, {"p99_s", l.p99},
                                {"max_s", l.max}});
      for (const auto& r : rows)
        j["rows"].push_back({{"figure", r.figure}, {"backend", r.backend}, {"intervals", r.intervals},
                             {"batch", r.batch}, {"median_s", r.medianSeconds}, {"min_s", r.minSeconds},
                             {"max_s", r.maxSeconds}, {"per_edge_ms", 1e3 * r.medianSeconds / double(r.batch)},
                             {"edges_per_s", double(r.batch) / r.medianSeconds},
                             {"iterations_per_start", r.itersPerStart}, {"converged_share", r.convergedShare},
                             {"pack_ms", r.packMs}, {"gpu_ms", r.gpuMs}, {"unpack_ms", r.unpackMs},
                             {"wait_ms", r.waitMs}, {"total_ms", r.totalMs}, {"free_ms", r.freeMs},
                             {"iterations", r.iterations}, {"flops", r.flops}, {"flops_exact", r.flopsExact},
                             {"gflop_per_s", r.flops >= 0 ? 1e-9 * r.flops / r.medianSeconds : -1.0}});
      std::ofstream out(json);
      out << j.dump(2) << "\n";
      if (!out) {
        std::cerr << "bench_trajopt: cannot write " << json << "\n";
        return 1;
      }
    }
    return 0;
  } catch (const UsageError& e) {
    std::cerr << "bench_trajopt: " << e.message << "\n(see --help)\n";
    return 2;
  }
} catch (const std::exception& e) {
  std::cerr << "bench_trajopt: error: " << e.what() << "\n";
  return 1;
}
