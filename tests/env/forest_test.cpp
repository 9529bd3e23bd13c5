// Forest2D: the grid query against brute force (std::hypot, written here) on many seeded
// points and awkward forests; construction errors; seeded generation: determinism, the
// documented draw order, counts, clearings, gaps, and requests that cannot be met.
#include "gto/env/forest.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using gto::env::Forest2D;
using gto::env::ForestParams;
using gto::env::Rect;
using gto::env::Tree;

/// Signed distance to the outside of the rectangle, written independently of the library.
double refRect(const Rect& b, double x, double y) {
  if (x >= b.xmin && x <= b.xmax && y >= b.ymin && y <= b.ymax)
    return std::min({x - b.xmin, b.xmax - x, y - b.ymin, b.ymax - y});
  const double dx = std::max({b.xmin - x, 0.0, x - b.xmax}), dy = std::max({b.ymin - y, 0.0, y - b.ymax});
  return -std::hypot(dx, dy);
}

double refTree(const Tree& t, double x, double y) { return std::hypot(x - t.x, y - t.y) - t.radius; }

/// Brute force over every tree: the smallest surface distance (+inf without trees).
double refTrees(const Forest2D& f, double x, double y) {
  double best = std::numeric_limits<double>::infinity();
  for (const Tree& t : f.trees()) best = std::min(best, refTree(t, x, y));
  return best;
}

/// Compares the grid with brute force at n points uniform in box.
void expectMatchesBruteForce(const Forest2D& f, const Rect& box, int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(box.xmin, box.xmax), uy(box.ymin, box.ymax);
  int inside = 0;
  for (int k = 0; k < n; ++k) {
    const double x = ux(rng), y = uy(rng);
    const double trees = refTrees(f, x, y);
    const double want = std::min(refRect(f.bounds(), x, y), trees);
    ASSERT_NEAR(f.clearance(x, y), want, 1e-12) << "point " << k << " (" << x << ", " << y << ")";
    ASSERT_NEAR(f.treeClearance(x, y), trees, 1e-12) << "point " << k;
    const int i = f.nearestTree(x, y);
    ASSERT_GE(i, 0);
    ASSERT_NEAR(refTree(f.trees()[i], x, y), trees, 1e-12) << "point " << k;
    inside += trees < 0 ? 1 : 0;
  }
  EXPECT_GT(inside, 0) << "the points should hit some trees";
}

ForestParams params(int trees, double rmin, double rmax, std::uint64_t seed) {
  ForestParams p;
  p.trees = trees;
  p.minRadius = rmin;
  p.maxRadius = rmax;
  p.seed = seed;
  return p;
}

TEST(ForestClearance, RectangleValues) {
  const Forest2D f(Rect{0, 0, 10, 20}, {});
  EXPECT_DOUBLE_EQ(f.clearance(1, 5), 1.0);
  EXPECT_DOUBLE_EQ(f.clearance(5, 10), 5.0);
  EXPECT_DOUBLE_EQ(f.clearance(9.5, 19), 0.5);
  EXPECT_DOUBLE_EQ(f.clearance(-3, -4), -5.0);  // outside a corner: minus the Euclidean distance
  EXPECT_DOUBLE_EQ(f.clearance(12, 10), -2.0);
  EXPECT_DOUBLE_EQ(f.clearance(10, 20), 0.0);
  EXPECT_EQ(f.nearestTree(5, 5), -1);
  EXPECT_EQ(f.treeClearance(5, 5), std::numeric_limits<double>::infinity());
}

TEST(ForestClearance, TreeValues) {
  const Forest2D f(Rect{0, 0, 100, 100}, {{50, 50, 2}, {60, 50, 1}});
  EXPECT_DOUBLE_EQ(f.clearance(50, 50), -2.0);  // centre: the whole radius deep
  EXPECT_DOUBLE_EQ(f.clearance(55, 50), 3.0);   // 3 from the first surface, 4 from the second
  EXPECT_DOUBLE_EQ(f.clearance(56, 50), 3.0);   // 4 from the first surface, 3 from the second
  EXPECT_EQ(f.nearestTree(56, 50), 1);
  EXPECT_EQ(f.nearestTree(53, 54), 0);
  EXPECT_DOUBLE_EQ(f.clearance(53, 54), 3.0);
}

TEST(ForestClearance, GridMatchesBruteForceOnGeneratedForests) {
  const Forest2D f150 = gto::env::generateForest(params(150, 0.5, 2.0, 11));
  expectMatchesBruteForce(f150, Rect{-20, -20, 120, 120}, 20000, 1);
  ForestParams p = params(2000, 0.3, 1.0, 12);
  p.clearRadius = 3;
  const Forest2D f2000 = gto::env::generateForest(p);
  ASSERT_EQ(f2000.trees().size(), 2000u);
  expectMatchesBruteForce(f2000, Rect{-5, -5, 105, 105}, 5000, 2);
}

TEST(ForestClearance, GridMatchesBruteForceOnAwkwardForests) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  // Small trees, a few huge ones, overlaps, and trees centred outside the bounds.
  std::vector<Tree> trees;
  for (int i = 0; i < 300; ++i) trees.push_back({100 * U(rng), 100 * U(rng), 0.1 + 1.5 * U(rng)});
  trees.push_back({30, 30, 25});
  trees.push_back({70, 80, 12});
  trees.push_back({-50, 50, 3});
  trees.push_back({300, 300, 40});
  trees.push_back({70, 80, 12});  // a duplicate: ties go to the smaller index
  const Forest2D mixed(Rect{0, 0, 100, 100}, trees);
  expectMatchesBruteForce(mixed, Rect{-100, -100, 400, 400}, 20000, 4);
  EXPECT_EQ(mixed.nearestTree(70, 80), 301);
  // A long thin strip.
  std::vector<Tree> strip;
  for (int i = 0; i < 200; ++i) strip.push_back({1000 * U(rng), U(rng), 0.05 + 0.3 * U(rng)});
  const Forest2D thin(Rect{0, 0, 1000, 1}, strip);
  expectMatchesBruteForce(thin, Rect{-10, -1, 1010, 2}, 5000, 5);
  // Every tree at one point.
  const Forest2D same(Rect{0, 0, 10, 10}, std::vector<Tree>(20, Tree{5, 5, 1}));
  expectMatchesBruteForce(same, Rect{-5, -5, 15, 15}, 2000, 6);
  EXPECT_EQ(same.nearestTree(7, 7), 0);
}

TEST(ForestClearance, PointsOnCellEdgesAndFarAway) {
  const Forest2D f = gto::env::generateForest(params(400, 0.2, 1.5, 21));
  // Lattice points (cell edges fall on many of them) and very distant points.
  for (int i = -10; i <= 110; i += 1)
    for (int j = -10; j <= 110; j += 5) {
      const double x = i, y = j;
      ASSERT_NEAR(f.clearance(x, y), std::min(refRect(f.bounds(), x, y), refTrees(f, x, y)), 1e-12);
    }
  for (const auto& q : {std::array<double, 2>{1e6, -1e6}, {-3e5, 50}, {50, 7e7}, {1e15, 1e15}}) {
    EXPECT_NEAR(f.clearance(q[0], q[1]), refRect(f.bounds(), q[0], q[1]), 1e-12 * std::hypot(q[0], q[1]));
    EXPECT_NEAR(f.treeClearance(q[0], q[1]), refTrees(f, q[0], q[1]), 1e-12 * std::hypot(q[0], q[1]));
  }
}

TEST(ForestClearance, RejectsNonFinitePoints) {
  const Forest2D f(Rect{0, 0, 10, 10}, {{5, 5, 1}});
  EXPECT_THROW(f.clearance(std::nan(""), 1), std::invalid_argument);
  EXPECT_THROW(f.nearestTree(1, std::numeric_limits<double>::infinity()), std::invalid_argument);
  EXPECT_THROW(f.treeClearance(std::nan(""), std::nan("")), std::invalid_argument);
}

/// The what() of the std::invalid_argument that f throws ("" if none).
template <typename F>
std::string invalidArgument(F f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ForestConstruction, RejectsBadBoundsAndTrees) {
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  struct Case {
    Rect bounds;
    std::vector<Tree> trees;
    std::vector<std::string> expect;
  };
  const std::vector<Case> cases = {
      {{0, 0, 0, 10}, {}, {"bounds", "empty"}},
      {{0, 10, 10, 5}, {}, {"bounds", "empty"}},
      {{0, 0, nan, 10}, {}, {"bounds", "not finite"}},
      {{-inf, 0, 10, 10}, {}, {"bounds", "not finite"}},
      {{-1e308, 0, 1e308, 1}, {}, {"bounds", "too large"}},
      {{0, 0, 10, 10}, {{1, 1, 1}, {2, 2, 1}, {3, 3, -1}}, {"tree 2", "radius -1", "positive"}},
      {{0, 0, 10, 10}, {{1, 1, 0}}, {"tree 0", "radius 0", "positive"}},
      {{0, 0, 10, 10}, {{1, 1, 1}, {1, 1, inf}}, {"tree 1", "radius inf"}},
      {{0, 0, 10, 10}, {{1, 1, 1}, {1, 1, nan}}, {"tree 1", "radius"}},
      {{0, 0, 10, 10}, {{1, 1, 1}, {nan, 1, 1}}, {"tree 1", "centre", "not finite"}},
      {{0, 0, 10, 10}, {{1, -inf, 1}}, {"tree 0", "centre", "not finite"}},
  };
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const std::string msg = invalidArgument([&] { Forest2D f(cases[c].bounds, cases[c].trees); });
    ASSERT_FALSE(msg.empty()) << "case " << c << " was accepted";
    for (const auto& e : cases[c].expect) EXPECT_NE(msg.find(e), std::string::npos) << "case " << c << ": " << msg;
  }
}

// ---- Generation ---------------------------------------------------------------------------

bool sameTrees(const Forest2D& a, const Forest2D& b) {
  if (a.trees().size() != b.trees().size()) return false;
  for (std::size_t i = 0; i < a.trees().size(); ++i) {
    const Tree &s = a.trees()[i], &t = b.trees()[i];
    if (s.x != t.x || s.y != t.y || s.radius != t.radius) return false;
  }
  return true;
}

TEST(ForestGeneration, SameSeedSameForestOtherSeedOther) {
  const ForestParams p = params(150, 0.5, 2.0, 7);
  const Forest2D a = gto::env::generateForest(p), b = gto::env::generateForest(p);
  EXPECT_TRUE(sameTrees(a, b));
  ForestParams q = p;
  q.seed = 8;
  const Forest2D c = gto::env::generateForest(q);
  ASSERT_EQ(c.trees().size(), 150u);
  int same = 0;
  for (std::size_t i = 0; i < 150; ++i) same += a.trees()[i].x == c.trees()[i].x ? 1 : 0;
  EXPECT_EQ(same, 0);
}

TEST(ForestGeneration, FollowsTheDocumentedDrawOrder) {
  // The standard fixes mt19937_64's output: the 10000th value of the default seed.
  std::mt19937_64 check;
  check.discard(9999);
  ASSERT_EQ(check(), 9981545732273789042ull);
  // First tree, derived from the documented recipe: radius from one draw, then (x, y) pairs
  // until the clearings (no other trees yet) are respected.
  ForestParams p = params(3, 0.5, 2.0, 12345);
  p.clearRadius = 30;  // large, so that some candidates are rejected
  std::mt19937_64 rng(p.seed);
  auto unit = [&] { return static_cast<double>(rng() >> 11) / 9007199254740992.0; };
  const double r = std::fma(1.5, unit(), 0.5);
  double x, y;
  int rejected = 0;
  for (;;) {
    x = std::fma(100.0, unit(), 0.0);
    y = std::fma(100.0, unit(), 0.0);
    if (std::hypot(x - 5, y - 5) >= r + 30 && std::hypot(x - 95, y - 95) >= r + 30) break;
    ++rejected;
  }
  const Forest2D f = gto::env::generateForest(p);
  ASSERT_EQ(f.trees().size(), 3u);
  EXPECT_EQ(f.trees()[0].radius, r);
  EXPECT_EQ(f.trees()[0].x, x);
  EXPECT_EQ(f.trees()[0].y, y);
  EXPECT_GE(rejected, 0);
  // Pinned values: a change of the recipe (or a platform that draws differently) shows here.
  const Forest2D g = gto::env::generateForest(ForestParams{});
  ASSERT_EQ(g.trees().size(), 150u);
  EXPECT_EQ(g.trees()[0].x, 0x1.b480a4e9b6b82p+3);
  EXPECT_EQ(g.trees()[0].y, 0x1.68f8cff3600f8p+5);
  EXPECT_EQ(g.trees()[149].radius, 0x1.22c53bc7707bap+0);
}

/// Brute-force checks of a generated forest against its parameters.
void expectRespects(const Forest2D& f, const ForestParams& p) {
  const auto& t = f.trees();
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_GE(t[i].radius, p.minRadius);
    EXPECT_LE(t[i].radius, p.maxRadius);
    EXPECT_GE(t[i].x, p.bounds.xmin);
    EXPECT_LE(t[i].x, p.bounds.xmax);
    EXPECT_GE(t[i].y, p.bounds.ymin);
    EXPECT_LE(t[i].y, p.bounds.ymax);
    EXPECT_GE(refTree(t[i], p.clearStart[0], p.clearStart[1]), p.clearRadius - 1e-12) << "tree " << i;
    EXPECT_GE(refTree(t[i], p.clearGoal[0], p.clearGoal[1]), p.clearRadius - 1e-12) << "tree " << i;
    for (std::size_t j = 0; j < i; ++j)
      ASSERT_GE(std::hypot(t[i].x - t[j].x, t[i].y - t[j].y) - t[i].radius - t[j].radius, p.minGap - 1e-12)
          << "trees " << j << " and " << i;
  }
}

TEST(ForestGeneration, CountsClearingsAndGaps) {
  ForestParams p = params(150, 0.5, 2.0, 3);
  p.minGap = 1.5;
  const Forest2D f = gto::env::generateForest(p);
  EXPECT_EQ(f.trees().size(), 150u);
  expectRespects(f, p);

  ForestParams d = params(0, 0.3, 1.2, 4);
  d.bounds = Rect{-20, 10, 60, 50};  // 80 x 40 m
  d.density = 0.05;                  // 160 trees
  d.clearStart = {-10, 20};
  d.clearGoal = {50, 40};
  d.clearRadius = 5;
  d.minGap = 0.5;
  const Forest2D g = gto::env::generateForest(d);
  EXPECT_EQ(g.trees().size(), 160u);
  EXPECT_EQ(gto::env::requestedTreeCount(d), 160);
  expectRespects(g, d);

  ForestParams none = params(0, 0.5, 2.0, 5);
  EXPECT_TRUE(gto::env::generateForest(none).trees().empty());
  ForestParams fixed = params(40, 1.25, 1.25, 6);  // a single radius
  const Forest2D one = gto::env::generateForest(fixed);
  EXPECT_EQ(one.trees().size(), 40u);
  for (const Tree& t : one.trees()) EXPECT_EQ(t.radius, 1.25);
}

TEST(ForestGeneration, ImpossibleRequestsFailQuicklyWithAClearMessage) {
  struct Case {
    ForestParams p;
    std::string expect;
  };
  ForestParams crowded = params(5000, 1.0, 2.0, 1);  // ~36000 m^2 of trees in 10000 m^2
  ForestParams cleared = params(5, 0.5, 1.0, 1);
  cleared.bounds = Rect{0, 0, 10, 10};
  cleared.clearStart = {5, 5};
  cleared.clearRadius = 20;  // the clearing covers everything
  ForestParams gapped = params(100, 0.5, 0.5, 1);
  gapped.minGap = 20;  // about 25 fit
  for (const Case& c :
       {Case{crowded, "of 5000 trees"}, Case{cleared, "placed only 0 of 5"}, Case{gapped, "of 100 trees"}}) {
    const auto t0 = std::chrono::steady_clock::now();
    std::string msg;
    try {
      gto::env::generateForest(c.p);
    } catch (const std::runtime_error& e) {
      msg = e.what();
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_NE(msg.find(c.expect), std::string::npos) << msg;
    EXPECT_NE(msg.find("no free spot in 10000 draws"), std::string::npos) << msg;
    EXPECT_LT(s, 20.0) << "generation must give up, not search for ever";
  }
}

TEST(ForestGeneration, RejectsBadParameters) {
  const double nan = std::nan("");
  struct Case {
    ForestParams p;
    std::string expect;
  };
  std::vector<Case> cases;
  auto add = [&](auto edit, const std::string& expect) {
    ForestParams p;
    edit(p);
    cases.push_back({p, expect});
  };
  add([](ForestParams& p) { p.bounds = Rect{0, 0, -1, 10}; }, "ForestParams::bounds");
  add([](ForestParams& p) { p.trees = -1; }, "ForestParams::trees = -1");
  add([](ForestParams& p) { p.trees = 2000000; }, "ForestParams::trees = 2000000");
  add([](ForestParams& p) { p.density = -0.1; }, "ForestParams::density = -0.1");
  add([&](ForestParams& p) { p.density = nan; }, "ForestParams::density");
  add([](ForestParams& p) { p.density = 1e3; }, "more than");
  add([](ForestParams& p) { p.minRadius = 0; }, "ForestParams::minRadius = 0");
  add([](ForestParams& p) { p.maxRadius = 0.2; }, "ForestParams::maxRadius = 0.2");
  add([&](ForestParams& p) { p.maxRadius = nan; }, "ForestParams::maxRadius");
  add([&](ForestParams& p) { p.clearStart[1] = nan; }, "ForestParams::clearStart[1]");
  add([&](ForestParams& p) { p.clearGoal[0] = nan; }, "ForestParams::clearGoal[0]");
  add([](ForestParams& p) { p.clearRadius = -1; }, "ForestParams::clearRadius = -1");
  add([](ForestParams& p) { p.minGap = -0.5; }, "ForestParams::minGap = -0.5");
  add([](ForestParams& p) { p.maxAttempts = 0; }, "ForestParams::maxAttempts = 0");
  for (const Case& c : cases) {
    const std::string msg = invalidArgument([&] { gto::env::generateForest(c.p); });
    EXPECT_NE(msg.find(c.expect), std::string::npos) << "expected '" << c.expect << "', got '" << msg << "'";
  }
}

}  // namespace
