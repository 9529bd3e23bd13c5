// Scenario files: a valid file and a generated one load as written; every kind of bad file
// is rejected with a message naming the file and the fault; save then load is bit-exact.
#include "gto/env/scenario.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#ifndef GTO_ENV_TEST_DATA
#error "GTO_ENV_TEST_DATA must name tests/env/data"
#endif

namespace {

using gto::env::Forest2D;
using gto::env::Rect;
using gto::env::Scenario;
using gto::env::ScenarioError;
using gto::env::Tree;

std::string dataFile(const char* name) { return std::string(GTO_ENV_TEST_DATA) + "/" + name; }

/// The message of the ScenarioError that f throws; fails the test if it throws none.
template <typename F>
std::string scenarioError(F f) {
  try {
    f();
  } catch (const ScenarioError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ScenarioError";
  return "";
}

bool bitEqual(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(ScenarioFile, LoadsAValidFile) {
  const Scenario s = gto::env::loadScenario(dataFile("valid.json"));
  EXPECT_EQ(s.name, "three trees");
  EXPECT_EQ(s.forest.bounds().xmax, 40.0);
  EXPECT_EQ(s.forest.bounds().ymax, 30.0);
  ASSERT_EQ(s.forest.trees().size(), 3u);
  EXPECT_EQ(s.forest.trees()[1].x, 20.0);
  EXPECT_EQ(s.forest.trees()[2].radius, 0.75);
  EXPECT_EQ(s.start[2], 0.5);
  EXPECT_EQ(s.goal[0], 36.0);
  EXPECT_EQ(s.goal[2], -1.25);
  EXPECT_EQ(s.rho, 4.0);
  EXPECT_EQ(s.speed, 2.5);
  EXPECT_EQ(s.margin, 0.5);
}

TEST(ScenarioFile, GeneratedForestIsTheSeededOneWithClearingsAtStartAndGoal) {
  const Scenario s = gto::env::loadScenario(dataFile("generated.json"));
  gto::env::ForestParams p;
  p.bounds = Rect{0, 0, 100, 100};
  p.trees = 120;
  p.minRadius = 0.4;
  p.maxRadius = 1.8;
  p.clearRadius = 6;
  p.minGap = 0.25;
  p.seed = 42;
  p.clearStart = {8, 10};
  p.clearGoal = {90, 85};
  const Forest2D want = gto::env::generateForest(p);
  ASSERT_EQ(s.forest.trees().size(), 120u);
  for (std::size_t i = 0; i < 120; ++i) {
    EXPECT_EQ(s.forest.trees()[i].x, want.trees()[i].x);
    EXPECT_EQ(s.forest.trees()[i].y, want.trees()[i].y);
    EXPECT_EQ(s.forest.trees()[i].radius, want.trees()[i].radius);
  }
  EXPECT_GE(s.forest.treeClearance(8, 10), 6.0);
  EXPECT_GE(s.forest.treeClearance(90, 85), 6.0);
  EXPECT_EQ(s.rho, 5.0);  // defaults without "car"
  EXPECT_EQ(s.speed, 1.0);
  EXPECT_EQ(s.margin, 0.0);
}

TEST(ScenarioFile, BadFilesNameTheFileAndTheFault) {
  struct Case {
    const char* file;
    std::vector<std::string> expect;
  };
  const std::vector<Case> cases = {
      {"syntax_error.json", {"invalid JSON", "parse error at line 4, column 9"}},
      {"start_in_tree.json", {"start (2, 2) is inside tree 2 (centre (2.5, 2), radius 1) by 0.5 m"}},
      {"negative_radius.json", {"trees[1]: radius -0.5 must be positive"}},
      {"missing_goal.json", {"missing field \"goal\""}},
      {"no_such_file.json", {"cannot open", "No such file"}},
      {"", {"is a directory"}},  // the data folder itself
  };
  for (const Case& c : cases) {
    const std::string path = dataFile(c.file);
    const std::string msg = scenarioError([&] { gto::env::loadScenario(path); });
    EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << "message should start with the file name: " << msg;
    for (const auto& e : c.expect) EXPECT_NE(msg.find(e), std::string::npos) << c.file << ": " << msg;
  }
}

const char* const kBounds = "\"bounds\": [0, 0, 10, 10]";
const char* const kTrees = "\"trees\": [[5, 5, 1], [8, 2, 0.5]]";
const char* const kStart = "\"start\": [1, 1, 0]";
const char* const kGoal = "\"goal\": [9, 9, 0.5]";

/// The valid scenario {bounds, trees, start, goal} with the text `replace` replaced by `with`.
std::string base(const std::string& replace, const std::string& with) {
  std::string s = std::string(kBounds) + ", " + kTrees + ", " + kStart + ", " + kGoal;
  if (!replace.empty()) {
    const auto at = s.find(replace);
    EXPECT_NE(at, std::string::npos) << replace;
    s.replace(at, replace.size(), with);
  }
  return "{" + s + "}";
}

/// The valid scenario with more fields.
std::string plus(const std::string& extra) { return base(kGoal, std::string(kGoal) + ", " + extra); }

TEST(ScenarioText, EveryKindOfBadInputIsRejected) {
  struct Case {
    std::string text;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {"{\"bounds\": [0, 0, 10, 10],", "invalid JSON: [json.exception.parse_error.101] parse error at line 1"},
      {"[1, 2, 3]", "must be a JSON object, not an array"},
      {base(std::string(kBounds) + ", ", ""), "missing field \"bounds\""},
      {base(std::string(kStart) + ", ", ""), "missing field \"start\""},
      {base(std::string(", ") + kGoal, ""), "missing field \"goal\""},
      {base(std::string(kTrees) + ", ", ""), "missing field \"trees\" (or \"generate\")"},
      {plus("\"generate\": {}"), "either \"trees\" or \"generate\", not both"},
      {plus("\"trea\": 1"), "unknown field \"trea\""},
      {plus("\"car\": {\"rh\": 5}"), "unknown field \"rh\" in \"car\""},
      {base(kBounds, "\"bounds\": \"big\""), "bounds must be an array of 4 numbers, not a string"},
      {base(kBounds, "\"bounds\": [0, 0, 10]"), "bounds must have 4 numbers, not 3"},
      {base(kBounds, "\"bounds\": [0, 0, 0, 10]"), "bounds [0, 0, 0, 10] is empty"},
      {base(kBounds, "\"bounds\": [0, 0, 10, null]"), "bounds[3] must be a number, not null"},
      {base(kStart, "\"start\": [1, 1, \"north\"]"), "start[2] must be a number, not a string"},
      {base(kStart, "\"start\": null"), "start must be an array of 3 numbers, not null"},
      {base(kGoal, "\"goal\": {\"x\": 9}"), "goal must be an array of 3 numbers, not an object"},
      {base(kTrees, "\"trees\": {}"), "\"trees\" must be an array of [x, y, r], not an object"},
      {base(kTrees, "\"trees\": [[5, 5, 1], [8, 2]]"), "trees[1] must have 3 numbers, not 2"},
      {base(kTrees, "\"trees\": [[5, 5, 1], [8, 2, -0.5]]"), "trees[1]: radius -0.5 must be positive"},
      {base(kTrees, "\"trees\": [[5, 5, 0]]"), "trees[0]: radius 0 must be positive"},
      {base(kTrees, "\"trees\": [[5, 5, 1], [8, true, 1]]"), "trees[1][1] must be a number, not a boolean"},
      {base(kStart, "\"start\": [5.5, 5, 0]"), "start (5.5, 5) is inside tree 0 (centre (5, 5), radius 1) by 0.5 m"},
      {base(kGoal, "\"goal\": [8.25, 2, 0]"), "goal (8.25, 2) is inside tree 1 (centre (8, 2), radius 0.5) by 0.25 m"},
      {base(kGoal, "\"goal\": [12, 5, 0]"), "goal (12, 5) is outside the bounds [0, 0, 10, 10] by 2 m"},
      {base(kStart, "\"start\": [-3, -4, 0]"), "start (-3, -4) is outside the bounds [0, 0, 10, 10] by 5 m"},
      {plus("\"margin\": 1.5"),
       "start (1, 1) is 1 m from the edge of the bounds [0, 0, 10, 10], less than the margin 1.5 m"},
      {base(kStart, "\"start\": [3.5, 5, 0], \"margin\": 1"),
       "start (3.5, 5) is 0.5 m from tree 0 (centre (5, 5), radius 1), less than the margin 1 m"},
      {base(kStart, "\"start\": [1e999, 1, 0]"), "number overflow"},
      {plus("\"car\": {\"rho\": 0}"), "car.rho = 0 must be positive"},
      {plus("\"car\": {\"rho\": -5}"), "car.rho = -5 must be positive"},
      {plus("\"car\": {\"speed\": 0}"), "car.speed = 0 must be positive"},
      {plus("\"car\": 5"), "\"car\" must be an object, not an integer"},
      {plus("\"car\": {\"rho\": \"5\"}"), "car.rho must be a number, not a string"},
      {plus("\"margin\": -0.1"), "margin = -0.1 must be >= 0"},
      {plus("\"name\": 7"), "name must be a string, not an integer"},
      {base(kTrees, "\"generate\": [1]"), "\"generate\" must be an object, not an array"},
      {base(kTrees, "\"generate\": {\"minRadius\": -1}"), "generate: ForestParams::minRadius = -1"},
      {base(kTrees, "\"generate\": {\"trees\": 1.5}"), "generate.trees must be an integer, not a non-integer number"},
      {base(kTrees, "\"generate\": {\"trees\": 99999999999}"), "generate.trees = 99999999999 is out of range"},
      {base(kTrees, "\"generate\": {\"seed\": -3}"), "generate.seed must be an unsigned integer"},
      {base(kTrees, "\"generate\": {\"clearGoal\": [1]}"), "generate.clearGoal must have 2 numbers, not 1"},
      {base(kTrees, "\"generate\": {\"treez\": 3}"), "unknown field \"treez\" in \"generate\""},
      {base(kTrees, "\"generate\": {\"trees\": 500, \"minRadius\": 2, \"maxRadius\": 2, \"clearRadius\": 1}"),
       "generate: generateForest: placed only"},
  };
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const std::string msg = scenarioError([&] { gto::env::parseScenario(cases[c].text, "inline.json"); });
    EXPECT_EQ(msg.rfind("inline.json: ", 0), 0u) << "case " << c << ": " << msg;
    EXPECT_NE(msg.find(cases[c].expect), std::string::npos)
        << "case " << c << "\n  text: " << cases[c].text << "\n  expected: " << cases[c].expect << "\n  got: " << msg;
  }
  // The base itself is fine, and a pose exactly on a tree's surface is allowed with margin 0.
  EXPECT_NO_THROW(gto::env::parseScenario(base("", "")));
  EXPECT_NO_THROW(gto::env::parseScenario(base(kStart, "\"start\": [4, 5, 0]")));
}

TEST(ScenarioText, ValidateCatchesWhatJsonCannotSay) {
  Scenario s(Forest2D(Rect{0, 0, 10, 10}, {{5, 5, 1}}), {1, 1, 0}, {9, 9, 0});
  EXPECT_NO_THROW(gto::env::validateScenario(s));
  Scenario t = s;
  t.start[1] = std::nan("");
  EXPECT_NE(scenarioError([&] { gto::env::validateScenario(t, "mine"); }).find("mine: start[1] is not finite"),
            std::string::npos);
  t = s;
  t.speed = std::numeric_limits<double>::infinity();
  EXPECT_NE(scenarioError([&] { gto::env::validateScenario(t); }).find("car.speed = inf"), std::string::npos);
}

/// A double with all 53 bits random in [lo, hi).
double randomDouble(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}

TEST(ScenarioFile, SaveThenLoadIsBitExact) {
  std::mt19937_64 rng(77);
  std::vector<Tree> trees;
  for (int i = 0; i < 300; ++i)
    trees.push_back({randomDouble(rng, 20, 980), randomDouble(rng, -480, 480), randomDouble(rng, 1e-3, 9)});
  trees.push_back({1e-300, 3.0000000000000004, 5e-324});  // the smallest subnormal radius
  trees.push_back({-0.0, 0.1, 0.30000000000000004});
  Scenario s(Forest2D(Rect{-0.1, -500.25, 1000.0000000000001, 500.3}, trees));
  // Start and goal: random poses with enough clearance.
  for (auto* pose : {&s.start, &s.goal}) {
    do {
      *pose = {randomDouble(rng, 0, 1000), randomDouble(rng, -500, 500), randomDouble(rng, -100, 100)};
    } while (s.forest.clearance((*pose)[0], (*pose)[1]) < 0.2);
  }
  s.start[2] = -0.0;
  s.rho = randomDouble(rng, 1, 10);
  s.speed = 1e15 + 1;
  s.margin = 0x1.0p-40;
  s.name = "round trip \"quoted\" \\ and unicode: \xc3\xa9\n";
  const std::string path = ::testing::TempDir() + "gto_scenario_roundtrip.json";
  gto::env::saveScenario(s, path);
  const Scenario r = gto::env::loadScenario(path);
  std::remove(path.c_str());
  EXPECT_EQ(r.name, s.name);
  const Rect &a = s.forest.bounds(), &b = r.forest.bounds();
  EXPECT_TRUE(bitEqual(a.xmin, b.xmin) && bitEqual(a.ymin, b.ymin) && bitEqual(a.xmax, b.xmax) &&
              bitEqual(a.ymax, b.ymax));
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(bitEqual(s.start[k], r.start[k])) << k;
    EXPECT_TRUE(bitEqual(s.goal[k], r.goal[k])) << k;
  }
  EXPECT_TRUE(bitEqual(s.rho, r.rho));
  EXPECT_TRUE(bitEqual(s.speed, r.speed));
  EXPECT_TRUE(bitEqual(s.margin, r.margin));
  ASSERT_EQ(r.forest.trees().size(), s.forest.trees().size());
  for (std::size_t i = 0; i < trees.size(); ++i) {
    const Tree &p = s.forest.trees()[i], &q = r.forest.trees()[i];
    ASSERT_TRUE(bitEqual(p.x, q.x) && bitEqual(p.y, q.y) && bitEqual(p.radius, q.radius)) << "tree " << i;
  }
  EXPECT_EQ(gto::env::scenarioToJson(r), gto::env::scenarioToJson(s));
}

TEST(ScenarioFile, SaveRefusesBadScenariosAndBadPaths) {
  Scenario s(Forest2D(Rect{0, 0, 10, 10}, {{5, 5, 1}}), {5, 5.5, 0}, {9, 9, 0});  // start in the tree
  const std::string path = ::testing::TempDir() + "gto_scenario_refused.json";
  std::remove(path.c_str());
  const std::string msg = scenarioError([&] { gto::env::saveScenario(s, path); });
  EXPECT_EQ(msg.rfind(path + ": start (5, 5.5) is inside tree 0", 0), 0u) << msg;
  EXPECT_FALSE(std::ifstream(path).good()) << "nothing may be written";
  s.start = {1, 1, 0};
  const std::string bad = "/nonexistent-dir-gto/x.json";
  EXPECT_NE(scenarioError([&] { gto::env::saveScenario(s, bad); }).find(bad + ": cannot open for writing"),
            std::string::npos);
}

}  // namespace

namespace {

// The demos' default problem: corners, headings, the tree count and the clearings, and the
// same forest for the same seed (a different one for another seed).
TEST(ScenarioDefault, CornerToCornerIsTheGeneratedForestWithClearCorners) {
  const Scenario s = gto::env::cornerToCornerScenario(100, 150, 5, 3);
  EXPECT_EQ(s.forest.trees().size(), 150u);
  EXPECT_DOUBLE_EQ(s.rho, 5.0);
  EXPECT_DOUBLE_EQ(s.start[0], 5.0);
  EXPECT_DOUBLE_EQ(s.start[1], 5.0);
  EXPECT_DOUBLE_EQ(s.goal[0], 95.0);
  EXPECT_DOUBLE_EQ(s.goal[1], 95.0);
  EXPECT_NEAR(s.start[2], M_PI / 4, 1e-15);
  EXPECT_NEAR(s.goal[2], M_PI / 4, 1e-15);
  EXPECT_GE(s.forest.treeClearance(s.start[0], s.start[1]), 8.0);
  EXPECT_GE(s.forest.treeClearance(s.goal[0], s.goal[1]), 8.0);
  const Scenario again = gto::env::cornerToCornerScenario(100, 150, 5, 3);
  const Scenario other = gto::env::cornerToCornerScenario(100, 150, 5, 4);
  bool same = true, differs = false;
  for (std::size_t i = 0; i < s.forest.trees().size(); ++i) {
    const auto &a = s.forest.trees()[i], &b = again.forest.trees()[i], &c = other.forest.trees()[i];
    same = same && a.x == b.x && a.y == b.y && a.radius == b.radius;
    differs = differs || a.x != c.x;
  }
  EXPECT_TRUE(same);
  EXPECT_TRUE(differs);
  // A small forest scales its clearings (8% of the side).
  const Scenario small = gto::env::cornerToCornerScenario(40, 12, 3, 1);
  EXPECT_GE(small.forest.treeClearance(2, 2), 0.08 * 40);
  EXPECT_THROW(gto::env::cornerToCornerScenario(10, 100000, 1, 1), std::exception);  // cannot fit
}

}  // namespace
