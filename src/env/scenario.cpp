// Scenario files: parsing with field-by-field checks and messages that say where, writing
// in the shortest exact form of every double.
#include "gto/env/scenario.h"

#include <cerrno>
#include <climits>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <utility>
#include <vector>

#include "gto/env/clearance.h"

namespace gto::env {

namespace {

using nlohmann::json;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string point(double x, double y) { return "(" + num(x) + ", " + num(y) + ")"; }

/// Reads one JSON document into checked values; every failure names the origin and the field.
class Reader {
 public:
  explicit Reader(std::string origin) : origin_(std::move(origin)) {}

  [[noreturn]] void fail(const std::string& what) const { throw ScenarioError(origin_ + ": " + what); }

  /// The object's fields must all be among `allowed` (catches misspelt fields).
  void onlyKeys(const json& obj, const std::string& where, std::initializer_list<const char*> allowed) const {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      bool ok = false;
      for (const char* a : allowed) ok = ok || it.key() == a;
      if (!ok) {
        std::string list;
        for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + "\"" + a + "\"";
        fail("unknown field \"" + it.key() + "\"" + (where.empty() ? "" : " in " + where) + " (known: " + list + ")");
      }
    }
  }

  /// obj[key], or nullptr if absent.
  static const json* find(const json& obj, const char* key) {
    const auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }

  const json& required(const json& obj, const char* key, const std::string& where) const {
    const json* v = find(obj, key);
    if (v == nullptr) fail("missing field \"" + std::string(key) + "\"" + (where.empty() ? "" : " in " + where));
    return *v;
  }

  double number(const json& v, const std::string& name) const {
    if (!v.is_number()) fail(name + " must be a number, not " + typeName(v));
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(name + " is not finite");
    return d;
  }

  template <std::size_t N>
  std::array<double, N> numbers(const json& v, const std::string& name) const {
    if (!v.is_array()) fail(name + " must be an array of " + std::to_string(N) + " numbers, not " + typeName(v));
    if (v.size() != N) fail(name + " must have " + std::to_string(N) + " numbers, not " + std::to_string(v.size()));
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = number(v[i], name + "[" + std::to_string(i) + "]");
    return out;
  }

  long long integer(const json& v, const std::string& name) const {
    if (!v.is_number_integer()) fail(name + " must be an integer, not " + typeName(v));
    if (v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(LLONG_MAX))
      fail(name + " is too large");
    return v.get<long long>();
  }

  static std::string typeName(const json& v) {
    if (v.is_number_float()) return "a non-integer number";
    if (v.is_number()) return "an integer";
    const std::string t = v.type_name();
    return (t == "array" || t == "object") ? "an " + t : (t == "null" ? "null" : "a " + t);
  }

  const std::string& origin() const { return origin_; }

 private:
  std::string origin_;
};

/// The "generate" object, with the scenario's bounds and (by default) clearings at start and goal.
ForestParams readGenerate(const Reader& r, const json& g, const Rect& bounds, const std::array<double, 3>& start,
                          const std::array<double, 3>& goal) {
  if (!g.is_object()) r.fail("\"generate\" must be an object, not " + Reader::typeName(g));
  r.onlyKeys(g, "\"generate\"",
             {"trees", "density", "minRadius", "maxRadius", "clearStart", "clearGoal", "clearRadius", "minGap", "seed",
              "maxAttempts"});
  ForestParams p;
  p.bounds = bounds;
  p.clearStart = {start[0], start[1]};
  p.clearGoal = {goal[0], goal[1]};
  auto dbl = [&](const char* key, double* out) {
    if (const json* v = Reader::find(g, key)) *out = r.number(*v, std::string("generate.") + key);
  };
  auto count = [&](const char* key, int* out) {
    if (const json* v = Reader::find(g, key)) {
      const long long n = r.integer(*v, std::string("generate.") + key);
      if (n < INT_MIN || n > INT_MAX)
        r.fail(std::string("generate.") + key + " = " + std::to_string(n) + " is out of range");
      *out = static_cast<int>(n);
    }
  };
  count("trees", &p.trees);
  count("maxAttempts", &p.maxAttempts);
  dbl("density", &p.density);
  dbl("minRadius", &p.minRadius);
  dbl("maxRadius", &p.maxRadius);
  dbl("clearRadius", &p.clearRadius);
  dbl("minGap", &p.minGap);
  if (const json* v = Reader::find(g, "clearStart")) p.clearStart = r.numbers<2>(*v, "generate.clearStart");
  if (const json* v = Reader::find(g, "clearGoal")) p.clearGoal = r.numbers<2>(*v, "generate.clearGoal");
  if (const json* v = Reader::find(g, "seed")) {
    if (!v->is_number_unsigned()) r.fail("generate.seed must be an unsigned integer, not " + Reader::typeName(*v));
    p.seed = v->get<std::uint64_t>();
  }
  return p;
}

std::vector<Tree> readTrees(const Reader& r, const json& t) {
  if (!t.is_array()) r.fail("\"trees\" must be an array of [x, y, r], not " + Reader::typeName(t));
  std::vector<Tree> trees;
  trees.reserve(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    const std::string name = "trees[" + std::to_string(i) + "]";
    const auto v = r.numbers<3>(t[i], name);
    if (!(v[2] > 0)) r.fail(name + ": radius " + num(v[2]) + " must be positive");
    trees.push_back({v[0], v[1], v[2]});
  }
  return trees;
}

/// Throws unless the pose has at least `margin` clearance to the bounds' edges and the trees.
void checkPose(const Scenario& s, const std::array<double, 3>& pose, const char* which, const std::string& origin) {
  auto fail = [&](const std::string& what) { throw ScenarioError(origin + ": " + what); };
  const std::string name = std::string(which) + " " + point(pose[0], pose[1]);
  const Rect& b = s.forest.bounds();
  const double edge = rectClearance(b.xmin, b.ymin, b.xmax, b.ymax, pose[0], pose[1]);
  const std::string bounds = "[" + num(b.xmin) + ", " + num(b.ymin) + ", " + num(b.xmax) + ", " + num(b.ymax) + "]";
  if (edge < 0) fail(name + " is outside the bounds " + bounds + " by " + num(-edge) + " m");
  if (edge < s.margin)
    fail(name + " is " + num(edge) + " m from the edge of the bounds " + bounds + ", less than the margin " +
         num(s.margin) + " m");
  const int i = s.forest.nearestTree(pose[0], pose[1]);
  if (i < 0) return;
  const Tree& t = s.forest.trees()[i];
  const double d = circleSurfaceDistance(t.x, t.y, t.radius, pose[0], pose[1]);
  const std::string tree =
      "tree " + std::to_string(i) + " (centre " + point(t.x, t.y) + ", radius " + num(t.radius) + ")";
  if (d < 0) fail(name + " is inside " + tree + " by " + num(-d) + " m");
  if (d < s.margin) fail(name + " is " + num(d) + " m from " + tree + ", less than the margin " + num(s.margin) + " m");
}

}  // namespace

void validateScenario(const Scenario& s, const std::string& origin) {
  auto fail = [&](const std::string& what) { throw ScenarioError(origin + ": " + what); };
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(s.start[k])) fail("start[" + std::to_string(k) + "] is not finite");
    if (!std::isfinite(s.goal[k])) fail("goal[" + std::to_string(k) + "] is not finite");
  }
  if (!(s.rho > 0) || !std::isfinite(s.rho)) fail("car.rho = " + num(s.rho) + " must be positive and finite");
  if (!(s.speed > 0) || !std::isfinite(s.speed)) fail("car.speed = " + num(s.speed) + " must be positive and finite");
  if (!(s.margin >= 0) || !std::isfinite(s.margin)) fail("margin = " + num(s.margin) + " must be >= 0 and finite");
  checkPose(s, s.start, "start", origin);
  checkPose(s, s.goal, "goal", origin);
}

Scenario parseScenario(const std::string& jsonText, const std::string& origin) {
  const Reader r(origin);
  json doc;
  try {
    doc = json::parse(jsonText);
  } catch (const json::exception& e) {
    r.fail(std::string("invalid JSON: ") + e.what());
  }
  if (!doc.is_object()) r.fail("the scenario must be a JSON object, not " + Reader::typeName(doc));
  r.onlyKeys(doc, "", {"name", "bounds", "trees", "generate", "start", "goal", "car", "margin"});

  const auto bv = r.numbers<4>(r.required(doc, "bounds", ""), "bounds");
  const Rect bounds{bv[0], bv[1], bv[2], bv[3]};
  const auto start = r.numbers<3>(r.required(doc, "start", ""), "start");
  const auto goal = r.numbers<3>(r.required(doc, "goal", ""), "goal");

  const json* trees = Reader::find(doc, "trees");
  const json* gen = Reader::find(doc, "generate");
  if (trees != nullptr && gen != nullptr) r.fail("give either \"trees\" or \"generate\", not both");
  if (trees == nullptr && gen == nullptr) r.fail("missing field \"trees\" (or \"generate\")");
  std::optional<Forest2D> forest;
  try {
    if (trees != nullptr)
      forest.emplace(bounds, readTrees(r, *trees));
    else
      forest.emplace(generateForest(readGenerate(r, *gen, bounds, start, goal)));
  } catch (const ScenarioError&) {
    throw;
  } catch (const std::exception& e) {  // Forest2D's and generateForest's own checks
    r.fail(std::string(gen != nullptr ? "generate: " : "") + e.what());
  }

  Scenario s(std::move(*forest), start, goal);
  if (const json* car = Reader::find(doc, "car")) {
    if (!car->is_object()) r.fail("\"car\" must be an object, not " + Reader::typeName(*car));
    r.onlyKeys(*car, "\"car\"", {"rho", "speed"});
    if (const json* v = Reader::find(*car, "rho")) s.rho = r.number(*v, "car.rho");
    if (const json* v = Reader::find(*car, "speed")) s.speed = r.number(*v, "car.speed");
  }
  if (const json* v = Reader::find(doc, "margin")) s.margin = r.number(*v, "margin");
  if (const json* v = Reader::find(doc, "name")) {
    if (!v->is_string()) r.fail("name must be a string, not " + Reader::typeName(*v));
    s.name = v->get<std::string>();
  }
  validateScenario(s, origin);
  return s;
}

Scenario loadScenario(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ScenarioError(path + ": cannot read: it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path + ": cannot open: " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioError(path + ": read error: " + std::strerror(errno));
  return parseScenario(text.str(), path);
}

namespace {

/// nlohmann's number format: the shortest text that parses back to the same double.
std::string exact(double v) { return json(v).dump(); }

template <std::size_t N>
std::string list(const std::array<double, N>& a) {
  std::string s = "[";
  for (std::size_t i = 0; i < N; ++i) s += (i ? ", " : "") + exact(a[i]);
  return s + "]";
}

}  // namespace

std::string scenarioToJson(const Scenario& s) {
  const Rect& b = s.forest.bounds();
  std::string out = "{\n";
  // Invalid UTF-8 in the name becomes U+FFFD instead of an exception from the writer.
  out += "  \"name\": " + json(s.name).dump(-1, ' ', false, json::error_handler_t::replace) + ",\n";
  out += "  \"bounds\": " + list(std::array<double, 4>{b.xmin, b.ymin, b.xmax, b.ymax}) + ",\n";
  out += "  \"start\": " + list(s.start) + ",\n";
  out += "  \"goal\": " + list(s.goal) + ",\n";
  out += "  \"car\": {\"rho\": " + exact(s.rho) + ", \"speed\": " + exact(s.speed) + "},\n";
  out += "  \"margin\": " + exact(s.margin) + ",\n";
  const auto& trees = s.forest.trees();
  out += "  \"trees\": [";
  for (std::size_t i = 0; i < trees.size(); ++i)
    out += std::string(i ? ",\n    " : "\n    ") + list(std::array<double, 3>{trees[i].x, trees[i].y, trees[i].radius});
  out += trees.empty() ? "]\n" : "\n  ]\n";
  return out + "}\n";
}

void saveScenario(const Scenario& s, const std::string& path) {
  validateScenario(s, path);
  const std::string text = scenarioToJson(s);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw ScenarioError(path + ": cannot open for writing: " + std::strerror(errno));
  out << text;
  out.flush();
  if (!out) throw ScenarioError(path + ": write error: " + std::strerror(errno));
}

Scenario cornerToCornerScenario(double size, int trees, double rho, std::uint64_t seed) {
  ForestParams p;
  p.bounds = {0, 0, size, size};
  p.trees = trees;
  p.clearStart = {0.05 * size, 0.05 * size};
  p.clearGoal = {0.95 * size, 0.95 * size};
  p.clearRadius = std::min(8.0, 0.08 * size);
  p.seed = seed;
  const double heading = std::atan2(1.0, 1.0);
  Scenario s(generateForest(p), {p.clearStart[0], p.clearStart[1], heading}, {p.clearGoal[0], p.clearGoal[1], heading});
  s.rho = rho;
  s.name = "generated: " + std::to_string(trees) + " trees, " + std::to_string(int(size)) + " m, seed " +
           std::to_string(seed);
  validateScenario(s, "the generated scenario");
  return s;
}

}  // namespace gto::env
