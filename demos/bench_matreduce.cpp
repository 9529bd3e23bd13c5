/// @file
/// bench_matreduce: the seed's matrix-reduction benchmark, the ordered product of n 3x3 float
/// matrices (non-commutative), on the GPU kernels of cuda/matreduce.h and on one CPU core.
///
/// Inputs are seeded random rotations times (I + small perturbation), so the product stays
/// bounded; each result is compared with a float64 CPU product of the same float inputs.
/// Device times come from CUDA events over back-to-back calls (transfers excluded); an empty
/// kernel and a device-to-device copy of the same bytes are timed alongside as references.
/// Exit status: 0 all results within tolerance, 1 a result off or a CUDA error, 2 bad input.
#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>

#include "cuda/matreduce.h"
#include "gto/linalg.h"

namespace {

namespace po = boost::program_options;
using Mat3f = gto::Matrix<float, 3, 3>;
using Mat3d = gto::Matrix<double, 3, 3>;

constexpr std::size_t kMaxSize = std::size_t{1} << 28;

/// Bad command-line input: reported with exit status 2.
struct UsageError {
  std::string message;
};

// ---- Command line -------------------------------------------------------------------------

/// One size token: a decimal count ("12345") or a power of two ("2^13").
std::size_t parseSize(const std::string& token) {
  const bool pow2 = token.rfind("2^", 0) == 0;
  const std::string digits = pow2 ? token.substr(2) : token;
  std::uint64_t v = 0;
  const char* end = digits.data() + digits.size();
  const auto [ptr, ec] = std::from_chars(digits.data(), end, v);
  if (digits.empty() || ec != std::errc() || ptr != end)
    throw UsageError{"bad size '" + token + "': expected a positive integer or 2^k"};
  if (pow2) {
    if (v > 28) throw UsageError{"bad size '" + token + "': at most 2^28 matrices"};
    v = std::uint64_t{1} << v;
  }
  if (v == 0) throw UsageError{"bad size '" + token + "': need at least one matrix"};
  if (v > kMaxSize) throw UsageError{"bad size '" + token + "': at most 2^28 (268435456) matrices"};
  return static_cast<std::size_t>(v);
}

std::vector<std::string> splitList(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(item);
  if (list.empty() || list.back() == ',') out.push_back("");
  return out;
}

std::vector<std::size_t> parseSizes(const std::string& list) {
  std::vector<std::size_t> sizes;
  for (const std::string& t : splitList(list)) sizes.push_back(parseSize(t));
  return sizes;
}

/// The seed's 2^13 first, then 2^10 .. 2^24.
std::vector<std::size_t> defaultSizes() {
  std::vector<std::size_t> s{std::size_t{1} << 13};
  for (int k = 10; k <= 24; ++k)
    if (k != 13) s.push_back(std::size_t{1} << k);
  return s;
}

/// A benchmarked variant: a GPU kernel, or the CPU serial baseline.
struct Variant {
  std::string name;
  std::optional<gto::MatReduceKernel> kernel;  // empty: CPU serial
};

std::vector<Variant> allVariants() {
  std::vector<Variant> v;
  for (gto::MatReduceKernel k : gto::allMatReduceKernels()) v.push_back({gto::matReduceKernelName(k), k});
  v.push_back({"cpu", std::nullopt});
  return v;
}

std::vector<Variant> parseVariants(const std::string& list) {
  const std::vector<Variant> all = allVariants();
  if (list == "all") return all;
  std::vector<Variant> chosen;
  for (const std::string& name : splitList(list)) {
    const auto it = std::find_if(all.begin(), all.end(), [&](const Variant& v) { return v.name == name; });
    if (it == all.end()) {
      std::string known;
      for (const Variant& v : all) known += (known.empty() ? "" : ", ") + v.name;
      throw UsageError{"unknown kernel '" + name + "' (known: " + known + ", or all)"};
    }
    if (std::none_of(chosen.begin(), chosen.end(), [&](const Variant& v) { return v.name == name; }))
      chosen.push_back(*it);
  }
  return chosen;
}

struct Options {
  std::vector<std::size_t> sizes;
  std::vector<Variant> variants;
  int reps = 50;
  int warmup = 5;
  std::uint64_t seed = 42;
  double tolerance = 1e-3;
  std::string jsonPath;
  bool cpuOnly = false;
};

/// Parses argv; returns nothing when --help was asked for.
std::optional<Options> parseOptions(int argc, char** argv) {
  std::string sizes, kernels;
  Options o;
  po::options_description desc(
      "bench_matreduce: ordered product of n 3x3 float matrices on the GPU and one CPU core\nOptions");
  desc.add_options()("help,h", "this text")(
      "sizes", po::value(&sizes), "comma-separated matrix counts, decimal or 2^k (default: 2^13, then 2^10..2^24)")(
      "kernels", po::value(&kernels)->default_value("all"),
      "comma-separated: dynamic0..3, static0..3, onepass, eigen, cpu; or all")(
      "reps", po::value(&o.reps)->default_value(50), "timed back-to-back calls per loop (>= 1; the seed used 30)")(
      "warmup", po::value(&o.warmup)->default_value(5), "untimed calls before timing (>= 0)")(
      "seed", po::value(&o.seed)->default_value(42), "random seed of the inputs")(
      "tolerance", po::value(&o.tolerance)->default_value(1e-3), "largest relative error that passes")(
      "json", po::value(&o.jsonPath), "also write the results to this JSON file")(
      "cpu-only", po::bool_switch(&o.cpuOnly), "no GPU: check the CPU serial product against float64 only");
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(argc, argv).options(desc).run(), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    throw UsageError{std::string(e.what()) + " (see --help)"};
  }
  if (vm.count("help")) {
    std::cout << desc << "\n";
    return std::nullopt;
  }
  o.sizes = vm.count("sizes") ? parseSizes(sizes) : defaultSizes();
  o.variants = parseVariants(kernels);
  if (o.reps < 1) throw UsageError{"bad --reps " + std::to_string(o.reps) + ": need at least 1"};
  if (o.warmup < 0) throw UsageError{"bad --warmup " + std::to_string(o.warmup) + ": need at least 0"};
  if (!(o.tolerance > 0)) throw UsageError{"bad --tolerance: need a positive number"};
  if (o.cpuOnly) {
    std::vector<Variant> cpu;
    for (const Variant& v : o.variants)
      if (!v.kernel) cpu.push_back(v);
    if (cpu.empty()) throw UsageError{"--cpu-only needs the cpu kernel in --kernels"};
    o.variants = cpu;
  }
  return o;
}

// ---- Inputs and CPU products --------------------------------------------------------------

/// n row-major matrices R_i (I + E_i): R_i a uniformly random rotation, E_i entries uniform in
/// [-eps, eps]. The log of the product's norm random-walks by ~eps*sqrt(n): bounded for n <= 2^28.
std::vector<float> makeInputs(std::size_t n, std::uint64_t seed) {
  const double eps = 1e-4;
  std::mt19937_64 rng(seed ^ (0x9e3779b97f4a7c15ull * n));
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(-eps, eps);
  std::vector<float> out(9 * n);
  for (std::size_t m = 0; m < n; ++m) {
    double w = normal(rng), x = normal(rng), y = normal(rng), z = normal(rng);
    const double s = 1.0 / std::sqrt(w * w + x * x + y * y + z * z);
    w *= s, x *= s, y *= s, z *= s;
    const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
                         2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                         2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
    double p[9];
    for (int k = 0; k < 9; ++k) p[k] = (k % 4 == 0 ? 1.0 : 0.0) + uniform(rng);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        out[9 * m + 3 * i + j] =
            static_cast<float>(r[3 * i] * p[j] + r[3 * i + 1] * p[3 + j] + r[3 * i + 2] * p[6 + j]);
  }
  return out;
}

/// The float64 reference: the in-order product of the float inputs, in double.
std::array<double, 9> referenceProduct(const std::vector<float>& in) {
  Mat3d acc = Mat3d::identity();
  for (std::size_t m = 0; 9 * m < in.size(); ++m) {
    Mat3d a;
    for (int k = 0; k < 9; ++k) a[k] = in[9 * m + k];
    acc = acc * a;
  }
  std::array<double, 9> r{};
  for (int k = 0; k < 9; ++k) r[k] = acc[k];
  return r;
}

/// The CPU serial baseline: the in-order product in float with gto::Matrix on one core.
std::array<float, 9> cpuProduct(const std::vector<float>& in) {
  Mat3f acc = Mat3f::identity();
  for (std::size_t m = 0; 9 * m < in.size(); ++m) acc = acc * Mat3f::load(in.data() + 9 * m);
  std::array<float, 9> r{};
  for (int k = 0; k < 9; ++k) r[k] = acc[k];
  return r;
}

/// ||p - ref||_F / ||ref||_F; NaN if p has a NaN.
double relativeError(const std::array<float, 9>& p, const std::array<double, 9>& ref) {
  double num = 0, den = 0;
  for (int k = 0; k < 9; ++k) {
    num += (p[k] - ref[k]) * (p[k] - ref[k]);
    den += ref[k] * ref[k];
  }
  return std::sqrt(num / den);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

// ---- Results ------------------------------------------------------------------------------

struct Row {
  std::string name;
  double meanUs = 0, medianUs = 0;
  int calls = 0;
  double gbps = 0;       // bytes of the input read (copy: read + written) per second / 1e9
  double relError = -1;  // < 0: not a reduction
  bool ok = true;
};

struct SizeResult {
  std::size_t n = 0;
  int onePassBlocks = 0;
  bool onePassClustered = false;
  std::optional<Row> empty, copy;
  std::vector<Row> rows;
};

double inputBytes(std::size_t n) { return 36.0 * static_cast<double>(n); }

Row timeCpu(const std::vector<float>& in, const std::array<double, 9>& ref, int reps, double tol) {
  Row r{"cpu"};
  std::vector<double> us;
  std::array<float, 9> p{};
  const auto budget = std::chrono::milliseconds(300);
  const auto start = std::chrono::steady_clock::now();
  do {
    const auto t0 = std::chrono::steady_clock::now();
    p = cpuProduct(in);
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  } while (static_cast<int>(us.size()) < reps && (us.size() < 3 || std::chrono::steady_clock::now() - start < budget));
  double sum = 0;
  for (double u : us) sum += u;
  r.meanUs = sum / static_cast<double>(us.size());
  r.medianUs = median(us);
  r.calls = static_cast<int>(us.size());
  r.gbps = inputBytes(in.size() / 9) / (r.meanUs * 1e3);
  r.relError = relativeError(p, ref);
  r.ok = r.relError <= tol;
  return r;
}

Row fromTiming(const std::string& name, const gto::MatReduceTiming& t, double bytes) {
  Row r{name, t.meanUs, t.medianUs, t.calls, bytes / (t.meanUs * 1e3)};
  return r;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string sizeLabel(std::size_t n) {
  for (int k = 0; k < 40; ++k)
    if (n == std::size_t{1} << k) return "2^" + std::to_string(k) + " = " + std::to_string(n);
  return std::to_string(n);
}

void printSize(const SizeResult& s, std::size_t l2Bytes, bool gpu) {
  std::cout << "\n### n = " << sizeLabel(s.n) << " matrices (" << fmt("%.2f", inputBytes(s.n) / 1e6) << " MB";
  if (gpu) {
    std::cout << (inputBytes(s.n) <= static_cast<double>(l2Bytes) ? ", fits in L2" : ", exceeds L2")
              << "; one-pass grid " << s.onePassBlocks << (s.onePassBlocks == 1 ? " block" : " blocks")
              << (s.onePassClustered ? ", one cluster" : "");
  }
  std::cout << ")\n\n| kernel | mean µs | median µs | GB/s | × empty | rel. error |\n|---|---:|---:|---:|---:|---:|\n";
  const double emptyUs = s.empty ? s.empty->meanUs : 0;
  auto line = [&](const Row& r) {
    std::cout << "| " << r.name << " | " << fmt("%.2f", r.meanUs) << " | " << fmt("%.2f", r.medianUs) << " | "
              << (r.name == "empty" ? std::string("-") : fmt("%.1f", r.gbps)) << " | "
              << (emptyUs > 0 ? fmt("%.2f", r.meanUs / emptyUs) : std::string("-")) << " | "
              << (r.relError < 0 ? std::string("-") : fmt("%.2e", r.relError) + (r.ok ? "" : " FAIL")) << " |\n";
  };
  if (s.empty) line(*s.empty);
  if (s.copy) line(*s.copy);
  for (const Row& r : s.rows) line(r);
}

const Row* findRow(const SizeResult& s, const std::string& name) {
  for (const Row& r : s.rows)
    if (r.name == name) return &r;
  return nullptr;
}

/// The seed's Tables 1-2 (mean ms at one size, dynamic vs static) and 3-4 (registers, local bytes).
void printSeedTables(const std::vector<SizeResult>& results, const std::vector<Variant>& variants) {
  const SizeResult* s = nullptr;
  for (const SizeResult& r : results)
    if (r.n == 8192) s = &r;
  if (s == nullptr && !results.empty()) s = &results.front();
  if (s != nullptr) {
    std::cout << "\n### Seed Tables 1-2: mean ms per reduction, n = " << s->n << "\n\n| kernel | dynamic | static |\n|---|---:|---:|\n";
    for (int k = 0; k < 4; ++k) {
      const Row* d = findRow(*s, "dynamic" + std::to_string(k));
      const Row* st = findRow(*s, "static" + std::to_string(k));
      if (!d && !st) continue;
      std::cout << "| " << k << " | " << (d ? fmt("%.4f", d->meanUs / 1e3) : "-") << " | "
                << (st ? fmt("%.4f", st->meanUs / 1e3) : "-") << " |\n";
    }
  }
  std::cout << "\n### Seed Tables 3-4: registers and local memory (bytes) per thread\n\n"
               "| kernel | registers | local bytes | static smem bytes | threads/block |\n|---|---:|---:|---:|---:|\n";
  for (const Variant& v : variants) {
    if (!v.kernel) continue;
    const gto::MatReduceResources r = gto::matReduceResources(*v.kernel);
    std::cout << "| " << v.name << " | " << r.registers << " | " << r.localBytes << " | " << r.sharedBytes << " | "
              << r.threadsPerBlock << " |\n";
  }
}

/// The targets: one-pass at 2^13 (<= 5 µs, <= 1.4x empty) and at 2^24 (>= 80% of copy).
void printTargets(const std::vector<SizeResult>& results) {
  std::cout << "\n### Targets\n\n";
  for (const SizeResult& s : results) {
    const Row* best = nullptr;
    for (const Row& r : s.rows)
      if (r.name != "cpu" && (!best || r.meanUs < best->meanUs)) best = &r;
    if (!best || !s.empty || !s.copy) continue;
    if (s.n == 8192) {
      const double x = best->meanUs / s.empty->meanUs;
      std::cout << "- n = 2^13: best " << best->name << " " << fmt("%.2f", best->meanUs) << " µs (target <= 5: "
                << (best->meanUs <= 5 ? "met" : "MISSED") << "), " << fmt("%.2f", x) << "x empty kernel "
                << fmt("%.2f", s.empty->meanUs) << " µs (target <= 1.4: " << (x <= 1.4 ? "met" : "MISSED") << ")\n";
    }
    if (s.n == std::size_t{1} << 24) {
      const double frac = best->gbps / s.copy->gbps;
      std::cout << "- n = 2^24: best " << best->name << " " << fmt("%.1f", best->gbps) << " GB/s read, copy "
                << fmt("%.1f", s.copy->gbps) << " GB/s read+written: " << fmt("%.1f", 100 * frac)
                << "% (target >= 80: " << (frac >= 0.8 ? "met" : "MISSED") << ")\n";
    }
  }
}

nlohmann::json rowJson(const Row& r, double emptyUs) {
  nlohmann::json j{{"name", r.name}, {"mean_us", r.meanUs}, {"median_us", r.medianUs}, {"calls", r.calls}};
  if (r.name != "empty") j["gbps"] = r.gbps;
  if (emptyUs > 0) j["x_empty"] = r.meanUs / emptyUs;
  if (r.relError >= 0 || std::isnan(r.relError)) {
    j["rel_error"] = std::isnan(r.relError) ? nlohmann::json(nullptr) : nlohmann::json(r.relError);
    j["ok"] = r.ok;
  }
  return j;
}

std::string nowUtc() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

int run(const Options& o, const std::string& command) {
  const bool gpu = !o.cpuOnly;
  gto::MatReduceDeviceInfo dev;
  if (gpu) {
    if (gto::matReduceDeviceCount() == 0) {
      std::cerr << "bench_matreduce: no CUDA device found (run with --cpu-only for the CPU check)\n";
      return 1;
    }
    dev = gto::matReduceDeviceInfo();
  }
  const std::string date = nowUtc();
  std::cout << "# bench_matreduce — " << date << "\n# " << command << "\n";
  if (gpu)
    std::cout << "# " << dev.name << " (sm_" << dev.ccMajor << dev.ccMinor << ", " << dev.smCount << " SMs, L2 "
              << dev.l2Bytes / (1024 * 1024) << " MiB), driver " << dev.driverVersion << ", runtime "
              << dev.runtimeVersion << "\n";
  std::cout << "# reps " << o.reps << " back-to-back calls (+" << o.warmup << " warm-up), seed " << o.seed
            << ", tolerance " << o.tolerance << "; GB/s counts input bytes read (copy: read + written)\n";

  std::vector<SizeResult> results;
  bool allOk = true;
  for (std::size_t n : o.sizes) {
    SizeResult s;
    s.n = n;
    const std::vector<float> in = makeInputs(n, o.seed);
    const std::array<double, 9> ref = referenceProduct(in);
    std::optional<gto::MatReduceDevice> device;
    if (gpu) {
      device.emplace(in.data(), n);
      s.onePassBlocks = device->onePassBlocks();
      s.onePassClustered = device->onePassClustered();
      s.empty = fromTiming("empty", device->timeEmptyKernel(o.warmup, o.reps), 0);
      s.copy = fromTiming("copy", device->timeCopy(o.warmup, o.reps), 2 * inputBytes(n));
    }
    for (const Variant& v : o.variants) {
      if (!v.kernel) {
        s.rows.push_back(timeCpu(in, ref, o.reps, o.tolerance));
      } else {
        const std::array<float, 9> p = device->reduce(*v.kernel);
        Row r = fromTiming(v.name, device->time(*v.kernel, o.warmup, o.reps), inputBytes(n));
        r.relError = relativeError(p, ref);
        r.ok = r.relError <= o.tolerance;
        s.rows.push_back(r);
      }
      allOk = allOk && s.rows.back().ok;
    }
    printSize(s, dev.l2Bytes, gpu);
    std::cout.flush();
    results.push_back(std::move(s));
  }
  if (gpu) {
    printSeedTables(results, o.variants);
    printTargets(results);
  }
  std::cout << "\n" << (allOk ? "all results within tolerance" : "SOME RESULTS OFF (FAIL above)") << "\n";

  if (!o.jsonPath.empty()) {
    nlohmann::json j{{"benchmark", "bench_matreduce"}, {"date", date}, {"command", command},
                     {"reps", o.reps},                 {"warmup", o.warmup}, {"seed", o.seed},
                     {"tolerance", o.tolerance},       {"all_ok", allOk}};
    if (gpu) {
      j["device"] = {{"name", dev.name}, {"cc", std::to_string(dev.ccMajor) + "." + std::to_string(dev.ccMinor)},
                     {"sms", dev.smCount}, {"l2_bytes", dev.l2Bytes}, {"driver", dev.driverVersion},
                     {"runtime", dev.runtimeVersion}};
      nlohmann::json res = nlohmann::json::array();
      for (const Variant& v : o.variants) {
        if (!v.kernel) continue;
        const gto::MatReduceResources r = gto::matReduceResources(*v.kernel);
        res.push_back({{"name", v.name}, {"registers", r.registers}, {"local_bytes", r.localBytes},
                       {"static_smem_bytes", r.sharedBytes}, {"threads_per_block", r.threadsPerBlock}});
      }
      j["resources"] = res;
    }
    nlohmann::json sizes = nlohmann::json::array();
    for (const SizeResult& s : results) {
      const double emptyUs = s.empty ? s.empty->meanUs : 0;
      nlohmann::json js{{"n", s.n}, {"bytes", inputBytes(s.n)}};
      if (gpu) {
        js["onepass_blocks"] = s.onePassBlocks;
        js["onepass_clustered"] = s.onePassClustered;
      }
      if (s.empty) js["empty"] = rowJson(*s.empty, 0);
      if (s.copy) js["copy"] = rowJson(*s.copy, emptyUs);
      nlohmann::json rows = nlohmann::json::array();
      for (const Row& r : s.rows) rows.push_back(rowJson(r, emptyUs));
      js["kernels"] = rows;
      sizes.push_back(js);
    }
    j["sizes"] = sizes;
    std::ofstream f(o.jsonPath);
    f << j.dump(2) << "\n";
    if (!f) {
      std::cerr << "bench_matreduce: cannot write " << o.jsonPath << "\n";
      return 1;
    }
  }
  return allOk ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::string command = "bench_matreduce";
  for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
  try {
    const std::optional<Options> o = parseOptions(argc, argv);
    if (!o) return 0;
    return run(*o, command);
  } catch (const UsageError& e) {
    std::cerr << "bench_matreduce: " << e.message << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "bench_matreduce: error: " << e.what() << "\n";
    return 1;
  }
}
