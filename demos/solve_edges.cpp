/// @file
/// solve_edges: the batch Dubins steering solver as a command-line tool.
///
/// Reads a CSV with a header line naming at least the columns x0,y0,th0,x1,y1,th1,rho (any
/// order; other columns are carried along and otherwise ignored; no quoting), solves every
/// row as one edge on the chosen backend and writes one output row per input row, in
/// order: the input fields, then status,cost,tf,max_defect,max_bound_violation,iterations
/// (iterations: Newton iterations over all starts of the edge).
/// A malformed row (wrong field count, a field that is not a number) gets bad_input and the
/// other rows are still solved. Exit status: 0 when the output was written (whatever the
/// edges' statuses), 2 for bad usage or an unusable header, 1 for I/O or solver errors.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <boost/program_options.hpp>

#include "backend_factory.h"
#include "gto/colloc/backend.h"

namespace {

namespace po = boost::program_options;

struct UsageError {
  std::string message;
};

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

/// A whole field as a double (inf and nan are numbers too: the solver rejects them).
bool parseNumber(const std::string& field, double* out) {
  const std::string t = trim(field);
  if (t.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || errno == ERANGE) return false;
  *out = v;
  return true;
}

std::string formatDouble(double v) {
  if (std::isnan(v)) return "nan";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

int main(int argc, char** argv) try {
  std::string input, output, backendName = "parallel", precision = "double", cost = "length";
  double speed = 1.0;
  int intervals = 64, starts = gto::kMaxStarts, maxIterations = 200;
  bool dubinsWarm = false;
  unsigned threads = 0;
  po::options_description desc(
      "solve_edges: solve Dubins edges from a CSV file (or stdin) and write a CSV of results (or to stdout).\n"
      "Input: a header line naming at least x0,y0,th0,x1,y1,th1,rho (metres, radians; any order, other\n"
      "columns are carried along). Output: the input fields, then\n"
      "status,cost,tf,max_defect,max_bound_violation,iterations (status: converged, infeasible,\n"
      "max_iterations, numerical_failure, bad_input; cost [m], tf [s], max_defect [m, rad],\n"
      "max_bound_violation [rad/s], iterations: Newton iterations over all starts). Malformed rows get\n"
      "bad_input and the others are still solved.\n"
      "Options");
  desc.add_options()
      ("help,h", "print this help and exit")
      ("input,i", po::value(&input), "input CSV file (default: stdin)")
      ("output,o", po::value(&output), "output CSV file (default: stdout)")
      ("backend,b", po::value(&backendName)->default_value(backendName),
       ("solver backend: serial | parallel | cuda | ipopt (this build: " + gto::demo::availableBackends() + ")").c_str())
      ("speed,v", po::value(&speed)->default_value(speed), "forward speed v [m/s] for every edge (> 0)")
      ("intervals,n", po::value(&intervals)->default_value(intervals),
       ("collocation intervals N (2.." + std::to_string(gto::kMaxIntervals) + ")").c_str())
      ("starts,k", po::value(&starts)->default_value(starts),
       ("generic initial guesses per edge (1.." + std::to_string(gto::kMaxStarts) +
        "; 0 with --dubins-warm-start), best kept").c_str())
      ("dubins-warm-start", po::bool_switch(&dubinsWarm), "add the analytic Dubins path as a start (with -k 0 the only one)")
      ("precision", po::value(&precision)->default_value(precision), "double | float")
      ("cost", po::value(&cost)->default_value(cost), "length (v t_f) | chord (sum of knot distances)")
      ("max-iterations", po::value(&maxIterations)->default_value(maxIterations), "Newton iterations per start")
      ("threads", po::value(&threads)->default_value(0), "threads of the parallel backend (0: all cores)");
  po::positional_options_description pos;
  pos.add("input", 1);
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(argc, argv).options(desc).positional(pos).run(), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    std::cerr << "solve_edges: " << e.what() << "\n(see --help)\n";
    return 2;
  }
  if (vm.count("help")) {
    std::cout << desc << "\n";
    return 0;
  }
  try {
    if (!(speed > 0) || !std::isfinite(speed)) throw UsageError{"--speed must be positive and finite"};
    if (precision != "double" && precision != "float") throw UsageError{"--precision must be double or float"};
    if (cost != "length" && cost != "chord") throw UsageError{"--cost must be length or chord"};
    gto::SolveOptions opt;
    opt.intervals = intervals;
    opt.starts = starts;
    opt.dubinsWarmStart = dubinsWarm;
    opt.maxIterations = maxIterations;
    opt.precision = precision == "float" ? gto::Precision::kFloat : gto::Precision::kDouble;
    opt.cost = cost == "chord" ? gto::CostKind::kChordLength : gto::CostKind::kPathLength;
    try {
      gto::validateSolveOptions(opt);
    } catch (const std::invalid_argument& e) {
      throw UsageError{e.what()};
    }
    std::unique_ptr<gto::SteerBackend> backend;
    try {
      backend = gto::demo::makeBackend(backendName, threads);
    } catch (const std::invalid_argument& e) {
      throw UsageError{e.what()};
    }

    std::ifstream inFile;
    if (!input.empty()) {
      inFile.open(input);
      if (!inFile) {
        std::cerr << "solve_edges: cannot open " << input << "\n";
        return 1;
      }
    }
    std::istream& in = input.empty() ? std::cin : inFile;
    std::string headerLine;
    if (!std::getline(in, headerLine)) throw UsageError{"empty input: expected a header line"};
    const std::vector<std::string> header = splitCsv(headerLine);
    const char* required[7] = {"x0", "y0", "th0", "x1", "y1", "th1", "rho"};
    int col[7];
    for (int r = 0; r < 7; ++r) {
      col[r] = -1;
      for (std::size_t c = 0; c < header.size(); ++c)
        if (trim(header[c]) == required[r]) col[r] = static_cast<int>(c);
      if (col[r] < 0) throw UsageError{std::string("header lacks column '") + required[r] + "' (header: " + trim(headerLine) + ")"};
    }

    // One car per row (rho may differ); malformed rows get a query the solver rejects.
    std::vector<std::vector<std::string>> rows;
    std::vector<gto::EdgeQuery> queries;
    std::vector<gto::DubinsCar> cars;
    std::vector<std::string> rowError;
    std::string line;
    while (std::getline(in, line)) {
      if (trim(line).empty()) continue;
      std::vector<std::string> fields = splitCsv(line);
      std::string err;
      double v[7] = {0, 0, 0, 0, 0, 0, 0};
      if (fields.size() != header.size()) {
        err = "expected " + std::to_string(header.size()) + " fields, got " + std::to_string(fields.size());
      } else {
        for (int r = 0; r < 7 && err.empty(); ++r)
          if (!parseNumber(fields[col[r]], &v[r])) err = std::string("column ") + required[r] + " is not a number";
      }
      fields.resize(header.size());  // keep the output rectangular
      for (auto& f : fields) f = trim(f);
      gto::EdgeQuery q;
      q.start = {v[0], v[1], v[2]};
      q.goal = {v[3], v[4], v[5]};
      q.car = static_cast<std::uint32_t>(cars.size());
      cars.push_back({speed, err.empty() ? v[6] : 1.0});
      queries.push_back(q);
      rows.push_back(std::move(fields));
      rowError.push_back(err);
    }

    // Solve the well-formed rows in one batch; the rest keep bad_input.
    std::vector<gto::EdgeQuery> good;
    std::vector<std::size_t> goodIndex;
    for (std::size_t i = 0; i < queries.size(); ++i)
      if (rowError[i].empty()) {
        good.push_back(queries[i]);
        goodIndex.push_back(i);
      }
    std::vector<gto::EdgeResult> results(queries.size());
    for (std::size_t i = 0; i < queries.size(); ++i) {
      results[i].status = gto::EdgeStatus::kBadInput;
      results[i].cost = results[i].tf = results[i].maxDefect = results[i].maxBoundViolation = std::nan("");
    }
    if (!good.empty()) {
      const auto solved = backend->solve(good, cars, opt);
      for (std::size_t k = 0; k < good.size(); ++k) results[goodIndex[k]] = solved[k];
    }
    std::size_t badRows = 0;
    for (std::size_t i = 0; i < queries.size(); ++i)
      if (!rowError[i].empty()) {
        ++badRows;
        std::cerr << "solve_edges: row " << i + 1 << ": " << rowError[i] << "\n";
      } else if (results[i].status == gto::EdgeStatus::kBadInput) {
        std::cerr << "solve_edges: row " << i + 1 << ": " << results[i].message << "\n";
      }

    std::ofstream outFile;
    if (!output.empty()) {
      outFile.open(output);
      if (!outFile) {
        std::cerr << "solve_edges: cannot write " << output << "\n";
        return 1;
      }
    }
    std::ostream& out = output.empty() ? std::cout : outFile;
    for (std::size_t c = 0; c < header.size(); ++c) out << trim(header[c]) << ',';
    out << "status,cost,tf,max_defect,max_bound_violation,iterations\n";
    for (std::size_t i = 0; i < rows.size(); ++i) {
      for (const auto& f : rows[i]) out << f << ',';
      const gto::EdgeResult& r = results[i];
      const bool bad = r.status == gto::EdgeStatus::kBadInput;
      out << gto::edgeStatusName(r.status) << ',' << formatDouble(bad ? std::nan("") : r.cost) << ','
          << formatDouble(bad ? std::nan("") : r.tf) << ',' << formatDouble(bad ? std::nan("") : r.maxDefect) << ','
          << formatDouble(bad ? std::nan("") : r.maxBoundViolation) << ',' << r.totalIterations << '\n';
    }
    out.flush();
    if (!out) {
      std::cerr << "solve_edges: write failed\n";
      return 1;
    }
    std::cerr << "solve_edges: " << rows.size() << " rows, " << badRows << " malformed, backend " << backend->name()
              << ", N = " << intervals << "\n";
    return 0;
  } catch (const UsageError& e) {
    std::cerr << "solve_edges: " << e.message << "\n(see --help)\n";
    return 2;
  }
} catch (const std::exception& e) {
  std::cerr << "solve_edges: error: " << e.what() << "\n";
  return 1;
}
