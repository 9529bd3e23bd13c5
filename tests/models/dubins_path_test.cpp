// The analytic Dubins path against OMPL's DubinsStateSpace (where OMPL answers) and against
// RK4 integration of its own controls (everywhere, including pairs on which OMPL aborts).
#include "gto/models/dubins_path.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <type_traits>
#include <utility>
#include <random>
#include <vector>

#include "linalg/case.h"
#include "models/ompl_reference.h"

namespace {

using V3 = gto::Vector<double, 3>;

V3 pose(double x, double y, double th) {
  V3 v;
  v[0] = x;
  v[1] = y;
  v[2] = th;
  return v;
}

double angleDiff(double a, double b) { return std::remainder(a - b, 2.0 * M_PI); }

// Integrates the path's controls (unit speed, turn rate turn/rho per segment) with classic
// RK4 at `steps` steps per segment; independent of dubinsPoseAt's closed-form arcs.
V3 integrateRk4(const gto::DubinsPath<double>& p, const V3& a, int steps) {
  double s[3] = {a[0], a[1], a[2]};
  auto f = [](const double* q, double u, double* dq) {
    dq[0] = std::cos(q[2]);
    dq[1] = std::sin(q[2]);
    dq[2] = u;
  };
  for (int k = 0; k < 3; ++k) {
    const double u = gto::dubinsTurn(p.word, k) / p.rho;
    const double h = p.seg[k] * p.rho / steps;
    for (int i = 0; i < steps; ++i) {
      double k1[3], k2[3], k3[3], k4[3], t[3];
      f(s, u, k1);
      for (int j = 0; j < 3; ++j) t[j] = s[j] + 0.5 * h * k1[j];
      f(t, u, k2);
      for (int j = 0; j < 3; ++j) t[j] = s[j] + 0.5 * h * k2[j];
      f(t, u, k3);
      for (int j = 0; j < 3; ++j) t[j] = s[j] + h * k3[j];
      f(t, u, k4);
      for (int j = 0; j < 3; ++j) s[j] += h / 6.0 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
    }
  }
  return pose(s[0], s[1], s[2]);
}

// Random pairs in a 100 m square with random headings, plus close pairs (within 2 rho) where
// the CCC words and loops decide.
std::vector<gto::test::PosePair> randomPairs(int n, double rho, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-50.0, 50.0), near(-2.0 * rho, 2.0 * rho),
      yaw(-M_PI, M_PI);
  std::vector<gto::test::PosePair> pairs;
  for (int i = 0; i < n; ++i) {
    gto::test::PosePair p;
    p.a = {pos(rng), pos(rng), yaw(rng)};
    if (i % 3 == 0)
      p.b = {p.a[0] + near(rng), p.a[1] + near(rng), yaw(rng)};
    else
      p.b = {pos(rng), pos(rng), yaw(rng)};
    pairs.push_back(p);
  }
  return pairs;
}

void expectReachesGoal(const gto::DubinsPath<double>& p, const V3& a, const V3& b) {
  ASSERT_TRUE(p.valid);
  const double len = p.length();
  const V3 end = integrateRk4(p, a, 400);
  const double tol = 1e-7 * std::max(1.0, len);
  EXPECT_NEAR(end[0], b[0], tol) << gto::dubinsWordName(p.word);
  EXPECT_NEAR(end[1], b[1], tol) << gto::dubinsWordName(p.word);
  EXPECT_NEAR(angleDiff(end[2], b[2]), 0.0, 1e-7) << gto::dubinsWordName(p.word);
  const V3 closed = gto::dubinsPoseAt(p, a, len);
  EXPECT_NEAR(closed[0], end[0], tol);
  EXPECT_NEAR(closed[1], end[1], tol);
}

TEST(DubinsPath, MatchesOmplWhereOmplAnswers) {
  const double rho = 5.0;
  auto pairs = randomPairs(3000, rho, gto::test::kSeed);
  // OMPL-NOTES.md's reproducer, on which OMPL 1.5.2 aborts: the reference must isolate it
  // and still answer every other pair of its chunk.
  pairs.insert(pairs.begin() + 10, gto::test::PosePair{{8.4364326567969705, 72.634337283973878,
                                                        -2.072586958375032},
                                                       {-30.276581098735246, 2.0712486906542864,
                                                        -2.0696425265471046}});
  const auto ref = gto::test::omplDubinsDistances(pairs, rho);
  int compared = 0;
  for (size_t i = 0; i < pairs.size(); ++i) {
    const V3 a = pose(pairs[i].a[0], pairs[i].a[1], pairs[i].a[2]);
    const V3 b = pose(pairs[i].b[0], pairs[i].b[1], pairs[i].b[2]);
    const auto p = gto::dubinsShortestPath(a, b, rho);
    ASSERT_TRUE(p.valid) << i;
    if (!ref[i]) continue;
    ++compared;
    EXPECT_NEAR(p.length(), *ref[i], 1e-8 * std::max(1.0, *ref[i])) << "pair " << i;
  }
  // OMPL aborts on a few pairs only; all others must have been compared.
  EXPECT_GE(compared, 3000);
  RecordProperty("compared_with_ompl", compared);
}

TEST(DubinsPath, EveryFeasibleWordReachesTheGoal) {
  // Checks the formulas of the non-optimal words too: each feasible word, integrated with
  // RK4, must end at the goal pose.
  for (double rho : {0.7, 5.0, 23.0}) {
    const auto pairs = randomPairs(400, rho, gto::test::kSeed + 1);
    for (const auto& pp : pairs) {
      const V3 a = pose(pp.a[0], pp.a[1], pp.a[2]);
      const V3 b = pose(pp.b[0], pp.b[1], pp.b[2]);
      const double dx = b[0] - a[0], dy = b[1] - a[1];
      const double d = std::hypot(dx, dy) / rho, phi = std::atan2(dy, dx);
      const double al = gto::detail::mod2pi(a[2] - phi), be = gto::detail::mod2pi(b[2] - phi);
      for (int w = 0; w < gto::kDubinsWordCount; ++w) {
        gto::DubinsPath<double> p;
        p.rho = rho;
        p.valid = true;
        p.word = static_cast<gto::DubinsWord>(w);
        if (!gto::dubinsWordSegments(p.word, d, al, be, p.seg)) continue;
        for (double s : p.seg) EXPECT_GE(s, 0.0);
        expectReachesGoal(p, a, b);
      }
    }
  }
}

TEST(DubinsPath, RobustWhereOmplAborts) {
  // The reproducer from OMPL-NOTES.md: nearly parallel headings 80 m apart, rho = 5.
  const V3 a = pose(8.4364326567969705, 72.634337283973878, -2.072586958375032);
  const V3 b = pose(-30.276581098735246, 2.0712486906542864, -2.0696425265471046);
  const auto p = gto::dubinsShortestPath(a, b, 5.0);
  expectReachesGoal(p, a, b);
  // Nearly a straight line: the length is barely above the distance.
  const double dist = std::hypot(b[0] - a[0], b[1] - a[1]);
  EXPECT_GE(p.length(), dist - 1e-9);
  EXPECT_LT(p.length(), dist + 0.1);
  // Exactly collinear and aligned, and a tiny offset either side.
  for (double eps : {0.0, 1e-12, -1e-12, 1e-9}) {
    const V3 s = pose(0, 0, 0), g = pose(10, eps, 0);
    const auto q = gto::dubinsShortestPath(s, g, 1.0);
    expectReachesGoal(q, s, g);
    EXPECT_NEAR(q.length(), 10.0, 1e-6);
  }
}

TEST(DubinsPath, DegenerateAndBadInput) {
  const V3 a = pose(1, 2, 0.3);
  const auto same = gto::dubinsShortestPath(a, a, 2.0);
  ASSERT_TRUE(same.valid);
  EXPECT_NEAR(same.length(), 0.0, 1e-12);
  // Same position, reversed heading: a loop; it must still end at the goal.
  const V3 back = pose(1, 2, 0.3 + M_PI);
  const auto loop = gto::dubinsShortestPath(a, back, 2.0);
  expectReachesGoal(loop, a, back);
  EXPECT_GT(loop.length(), 2.0 * M_PI);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(gto::dubinsShortestPath(pose(nan, 0, 0), a, 1.0).valid);
  EXPECT_FALSE(gto::dubinsShortestPath(a, pose(0, 0, inf), 1.0).valid);
  EXPECT_FALSE(gto::dubinsShortestPath(a, back, 0.0).valid);
  EXPECT_FALSE(gto::dubinsShortestPath(a, back, -1.0).valid);
  EXPECT_FALSE(gto::dubinsShortestPath(a, back, nan).valid);
}

TEST(DubinsPath, FloatAgreesWithDouble) {
  const auto pairs = randomPairs(1000, 5.0, gto::test::kSeed + 2);
  for (const auto& pp : pairs) {
    const V3 a = pose(pp.a[0], pp.a[1], pp.a[2]), b = pose(pp.b[0], pp.b[1], pp.b[2]);
    gto::Vector<float, 3> af, bf;
    for (int j = 0; j < 3; ++j) {
      af[j] = static_cast<float>(a[j]);
      bf[j] = static_cast<float>(b[j]);
    }
    const auto pd = gto::dubinsShortestPath(a, b, 5.0);
    const auto pf = gto::dubinsShortestPath(af, bf, 5.0f);
    ASSERT_TRUE(pf.valid);
    // Words may differ where two are within float roundoff of each other; lengths may not.
    EXPECT_NEAR(pf.length(), pd.length(), 2e-4 * std::max(1.0, pd.length()));
  }
}

// The sampler gives dubinsPoseAt's poses (as values: an advance of length zero that it skips
// may only flip the sign of a zero), at random arclengths, every segment boundary exactly, 0,
// negative s and s past the end, for every word, in both precisions.
template <typename T>
void checkSamplerMatchesPoseAt(std::uint32_t seed) {
  using VT = gto::Vector<T, 3>;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-20.0, 20.0), ang(-M_PI, M_PI);
  int words[gto::kDubinsWordCount] = {};
  int poses = 0;
  for (int e = 0; e < 400; ++e) {
    const VT a(T(pos(rng)), T(pos(rng)), T(ang(rng))), b(T(pos(rng)), T(pos(rng)), T(ang(rng)));
    const T rho = T(0.5 + 5.0 * std::uniform_real_distribution<double>(0, 1)(rng));
    const gto::DubinsPath<T> p = gto::dubinsShortestPath(a, b, rho);
    ASSERT_TRUE(p.valid);
    ++words[int(p.word)];
    const gto::DubinsPathSampler<T> sampler(p, a);
    std::vector<T> s = {T(0), T(-1), rho * p.seg[0], rho * (p.seg[0] + p.seg[1]), p.length(), T(2) * p.length()};
    for (int i = 0; i < 40; ++i) s.push_back(T(std::uniform_real_distribution<double>(0, 1)(rng)) * p.length());
    for (const T si : s) {
      const VT want = gto::dubinsPoseAt(p, a, si), got = sampler.at(si);
      for (int j = 0; j < 3; ++j)
        ASSERT_EQ(got[j], want[j]) << "word " << gto::dubinsWordName(p.word) << " s " << si << " component " << j;
      ++poses;
    }
  }
  int seen = 0;
  for (int w : words) seen += w > 0 ? 1 : 0;
  EXPECT_GE(seen, 4) << "too few words among the random paths";
  EXPECT_EQ(poses, 400 * 46);
}

TEST(DubinsPath, SamplerGivesThePosesOfPoseAt) {
  checkSamplerMatchesPoseAt<double>(gto::test::kSeed + 11);
  checkSamplerMatchesPoseAt<float>(gto::test::kSeed + 12);
}

// ---- Degenerate pairs: sub-paths of paths and single arcs, as interpolation makes them ----

// Test tolerances relative to rho + the sub-path's length: the header accepts repaired paths
// that end within sqrt(eps) / 16 (rho + distance) of the goal, about 9e-10 (double) and 2e-5
// (float); float poses also carry their own rounding (~1e-6 rho at |x| ~ 10 rho).
template <typename T>
struct Tol;
template <>
struct Tol<double> {
  static constexpr double kEnd = 1e-9;  ///< end error [m] / (rho + length)
  static constexpr double kLen = 1e-9;  ///< excess length [m] / (rho + length)
  /// A turn closer than this to 2 pi [rad] may also come out as no turn: start and goal are
  /// then the same pose within the header's tolerance.
  static constexpr double kFullTurn = 1e-8;
};
template <>
struct Tol<float> {
  static constexpr double kEnd = 1e-4;
  static constexpr double kLen = 1e-4;
  static constexpr double kFullTurn = 1e-4;
};

// What dubinsShortestPath<T> returns for a -> b, judged in double: its length and how far
// it really ends from b (exact arcs from the start pose as T saw it).
struct Outcome {
  bool valid = false;
  double length = 0;
  double endError = 0;  // position error [m] + rho * heading error [rad]
  gto::DubinsWord word = gto::DubinsWord::kLSL;
};

template <typename T>
Outcome solve(const V3& a, const V3& b, double rho) {
  gto::Vector<T, 3> at, bt;
  V3 ad, bd;
  for (int j = 0; j < 3; ++j) {
    at[j] = static_cast<T>(a[j]);
    bt[j] = static_cast<T>(b[j]);
    ad[j] = at[j];
    bd[j] = bt[j];
  }
  const auto p = gto::dubinsShortestPath(at, bt, static_cast<T>(rho));
  Outcome o;
  o.valid = p.valid;
  if (!p.valid) return o;
  gto::DubinsPath<double> pd;
  pd.valid = true;
  pd.word = p.word;
  pd.rho = static_cast<T>(rho);
  for (int k = 0; k < 3; ++k) pd.seg[k] = p.seg[k];
  o.word = p.word;
  o.length = pd.length();
  const V3 end = gto::dubinsPoseAt(pd, ad, pd.length());
  o.endError = std::hypot(end[0] - bd[0], end[1] - bd[1]) + pd.rho * std::abs(angleDiff(end[2], bd[2]));
  return o;
}

// A path of random word and segment lengths (not necessarily shortest): outer arcs of 0 .. 3
// rad, a quarter of them 1e-12 .. 1e-2 (log-uniform); CSC straight parts of 1e-12 .. 1 rho
// (log-uniform); CCC middle arcs of pi .. 1.9 pi.
gto::DubinsPath<double> randomPath(std::mt19937& rng, double rho) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto logUniform = [&](double lo, double hi) { return lo * std::pow(hi / lo, u(rng)); };
  gto::DubinsPath<double> p;
  p.valid = true;
  p.rho = rho;
  p.word = static_cast<gto::DubinsWord>(rng() % gto::kDubinsWordCount);
  const bool ccc = p.word == gto::DubinsWord::kRLR || p.word == gto::DubinsWord::kLRL;
  for (int k = 0; k < 3; k += 2) p.seg[k] = rng() % 4 == 0 ? logUniform(1e-12, 1e-2) : 3.0 * u(rng);
  p.seg[1] = ccc ? M_PI * (1.0 + 0.9 * u(rng)) : logUniform(1e-12, 1.0);
  return p;
}

// Cut points along a path of length len with segment ends bounds[0..3]: uniform ones, pairs
// inside one segment, and segment ends shifted by 0, +-1e-12 .. +-1e-3 rho (so that cuts
// fall at, just before and just after arc ends, and around a short straight part).
std::vector<std::pair<double, double>> cuts(const double bounds[4], double rho, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double len = bounds[3];
  std::vector<std::pair<double, double>> out;
  auto add = [&](double s1, double s2) {
    s1 = std::clamp(s1, 0.0, len);
    s2 = std::clamp(s2, 0.0, len);
    if (s2 > s1) out.emplace_back(s1, s2);
  };
  for (int i = 0; i < 4; ++i) {
    const double x = len * u(rng), y = len * u(rng);
    add(std::min(x, y), std::max(x, y));
  }
  for (int k = 0; k < 3; ++k) {
    const double lo = bounds[k], w = bounds[k + 1] - bounds[k];
    for (int i = 0; i < 2; ++i) {
      const double x = lo + w * u(rng), y = lo + w * u(rng);
      add(std::min(x, y), std::max(x, y));
    }
  }
  const double shifts[] = {0.0, 1e-12, -1e-12, 1e-9, -1e-9, 1e-6, -1e-6, 1e-3, -1e-3};
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j)
      for (int r = 0; r < 3; ++r)
        add(bounds[i] + rho * shifts[rng() % 9], bounds[j] + rho * shifts[rng() % 9]);
  return out;
}

// For each cut s1 < s2 of path p from a: the shortest path between the poses at s1 and s2
// must end at the second within Tol<T>::kEnd (rho + s2 - s1) and be no longer than s2 - s1
// (+ Tol<T>::kLen (rho + s2 - s1)): no spurious 2 pi rho loop. If p is itself shortest
// (exact: double only), so are its sub-paths: the length must then also be no shorter, but
// for what a path that ends within the header's tolerance may save: dropping a tiny arc
// epsilon (which moves the end by at least rho epsilon) shortens it by up to 2 rho epsilon.
struct SubpathStats {
  int pairs = 0, failures = 0;
};

template <typename T>
void checkSubpaths(const gto::DubinsPath<double>& p, const V3& a, bool shortest, std::mt19937& rng,
                   SubpathStats* st) {
  const double rho = p.rho;
  const double bounds[4] = {0.0, rho * p.seg[0], rho * (p.seg[0] + p.seg[1]), p.length()};
  for (const auto& [s1, s2] : cuts(bounds, rho, rng)) {
    const V3 q1 = gto::dubinsPoseAt(p, a, s1), q2 = gto::dubinsPoseAt(p, a, s2);
    const Outcome o = solve<T>(q1, q2, rho);
    const double scale = rho + (s2 - s1);
    const bool ok = o.valid && o.endError <= Tol<T>::kEnd * scale &&
                    o.length <= (s2 - s1) + Tol<T>::kLen * scale &&
                    (!shortest || o.length >= (s2 - s1) - 4 * Tol<T>::kEnd * scale);
    ++st->pairs;
    if (ok) continue;
    if (++st->failures <= 10)
      ADD_FAILURE() << std::setprecision(17) << "sub-path of " << gto::dubinsWordName(p.word) << " (" << p.seg[0] << ", "
                    << p.seg[1] << ", " << p.seg[2] << ") x rho " << rho << " at [" << s1 << ", "
                    << s2 << "]: got " << gto::dubinsWordName(o.word) << " length " << o.length
                    << " (cut " << s2 - s1 << "), end error " << o.endError << "; pair ("
                    << q1[0] << ", " << q1[1] << ", " << q1[2] << ") -> (" << q2[0] << ", " << q2[1]
                    << ", " << q2[2] << ")";
  }
}

template <typename T>
void subpathsOfRandomPaths(unsigned seed) {
  SubpathStats st;
  std::mt19937 rng(seed);
  // rho = 0.01 puts the poses (within 50 m of the origin) 5000 rho out: their rounding then
  // matters (float cannot resolve such poses to its tolerance, so double only).
  std::vector<double> radii = {0.7, 5.0, 23.0};
  if (std::is_same<T, double>::value) radii.push_back(0.01);
  for (double rho : radii) {
    // Shortest paths of random pairs.
    for (const auto& pp : randomPairs(150, rho, seed + 1)) {
      const V3 a = pose(pp.a[0], pp.a[1], pp.a[2]), b = pose(pp.b[0], pp.b[1], pp.b[2]);
      const auto p = gto::dubinsShortestPath(a, b, rho);
      ASSERT_TRUE(p.valid);
      checkSubpaths<T>(p, a, true, rng, &st);
    }
    // Paths of random words with short straight parts and tiny arcs; shortest where the
    // analytic path between their ends is as long.
    std::uniform_real_distribution<double> pos(-50.0, 50.0), yaw(-M_PI, M_PI);
    for (int i = 0; i < 150; ++i) {
      const gto::DubinsPath<double> p = randomPath(rng, rho);
      const V3 a = pose(pos(rng), pos(rng), yaw(rng));
      const V3 b = gto::dubinsPoseAt(p, a, p.length());
      const double full = gto::dubinsShortestPath(a, b, rho).length();
      const bool shortest = std::is_same<T, double>::value && std::abs(full - p.length()) <= 1e-12 * (rho + full);
      checkSubpaths<T>(p, a, shortest, rng, &st);
    }
  }
  EXPECT_EQ(st.failures, 0) << "of " << st.pairs << " sub-path pairs";
  EXPECT_GE(st.pairs, 8000 * static_cast<int>(radii.size()));
  ::testing::Test::RecordProperty("pairs", st.pairs);
}

TEST(DubinsPath, SubpathsOfPathsAreNoLonger) { subpathsOfRandomPaths<double>(gto::test::kSeed + 3); }

TEST(DubinsPath, SubpathsOfPathsAreNoLongerInFloat) { subpathsOfRandomPaths<float>(gto::test::kSeed + 4); }

// Goal exactly on one of the start's turning circles, after an arc of phi: one arc of rho phi,
// for radii from 1e-3 to 1e3 and angles from 1e-12 to 2 pi - 1e-6, left and right.
template <typename T>
void singleArcs(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0), yaw(-M_PI, M_PI);
  std::vector<double> phis = {1e-12, 1e-10, 1e-8, 1e-6, 1e-4, 1e-2, 0.3, 1.0, M_PI / 2,
                              M_PI - 1e-9, M_PI, M_PI + 1e-9, 3.0, 5.0, 6.0, 2 * M_PI - 1e-2,
                              2 * M_PI - 1e-4, 2 * M_PI - 1e-6};
  for (int i = 0; i < 12; ++i) phis.push_back(2 * M_PI * u(rng));
  int n = 0, failures = 0;
  for (double rho : {1e-3, 0.7, 1.0, 5.0, 23.0, 1e3})
    for (double phi : phis)
      for (int side : {-1, 1})
        for (int r = 0; r < 4; ++r) {
          // Start within 10 rho of the origin (float resolves such poses to ~1e-6 rho).
          const double th0 = yaw(rng), x0 = rho * 20 * (u(rng) - 0.5), y0 = rho * 20 * (u(rng) - 0.5);
          const double cx = x0 - side * rho * std::sin(th0), cy = y0 + side * rho * std::cos(th0);
          const double th1 = th0 + side * phi;
          const V3 a = pose(x0, y0, th0);
          const V3 b = pose(cx + side * rho * std::sin(th1), cy - side * rho * std::cos(th1), th1);
          const Outcome o = solve<T>(a, b, rho);
          const double scale = rho * (1 + phi);
          const bool lengthOk = std::abs(o.length - rho * phi) <= Tol<T>::kLen * scale ||
                                (2 * M_PI - phi < Tol<T>::kFullTurn && o.length <= Tol<T>::kLen * scale);
          const bool ok = o.valid && o.endError <= Tol<T>::kEnd * scale && lengthOk;
          ++n;
          if (!ok && ++failures <= 10)
            ADD_FAILURE() << "rho " << rho << " phi " << phi << " side " << side << ": got "
                          << gto::dubinsWordName(o.word) << " length " << o.length << " (want "
                          << rho * phi << "), end error " << o.endError;
        }
  EXPECT_EQ(failures, 0) << "of " << n << " single-arc pairs";
  ::testing::Test::RecordProperty("pairs", n);
}

TEST(DubinsPath, GoalOnATurningCircleIsOneArc) { singleArcs<double>(gto::test::kSeed + 5); }

TEST(DubinsPath, GoalOnATurningCircleIsOneArcInFloat) { singleArcs<float>(gto::test::kSeed + 6); }

TEST(DubinsPath, ShortStraightFarFromTheOriginIsStraight) {
  // Goal a short way straight ahead, 5000 rho from the origin: the poses' rounding turns the
  // direction of the straight part by up to ~1e-12 rho / length, so LSL/RSR's arcs come out
  // at +-that or 2 pi - that; the result must still be the straight line.
  std::mt19937 rng(gto::test::kSeed + 8);
  std::uniform_real_distribution<double> u(0.0, 1.0), pos(-50.0, 50.0), yaw(-M_PI, M_PI);
  int failures = 0;
  const double rho = 0.01;
  for (int i = 0; i < 2000; ++i) {
    const double len = rho * std::pow(10.0, -9.0 + 9.0 * u(rng)), th = yaw(rng);
    const V3 a = pose(pos(rng), pos(rng), th), b = pose(a[0] + len * std::cos(th), a[1] + len * std::sin(th), th);
    const Outcome o = solve<double>(a, b, rho);
    const double scale = rho + len;
    if (!(o.valid && o.endError <= Tol<double>::kEnd * scale &&
          std::abs(o.length - len) <= Tol<double>::kLen * scale) &&
        ++failures <= 10)
      ADD_FAILURE() << std::setprecision(17) << "straight of " << len << " from (" << a[0] << ", " << a[1]
                    << ", " << a[2] << "): got " << gto::dubinsWordName(o.word) << " length " << o.length
                    << ", end error " << o.endError;
  }
  EXPECT_EQ(failures, 0) << "of 2000 straight pairs";
}

TEST(DubinsPath, GenericPairsKeepTheShortestWord) {
  // Where no repair can apply (d > 2, no arc near 2 pi) the result is the shortest feasible
  // word, bit for bit: the repairs change nothing on generic pairs.
  int n = 0, skipped = 0;
  for (double rho : {0.7, 5.0}) {
    for (const auto& pp : randomPairs(1000, rho, gto::test::kSeed + 7)) {
      const V3 a = pose(pp.a[0], pp.a[1], pp.a[2]), b = pose(pp.b[0], pp.b[1], pp.b[2]);
      const double dx = b[0] - a[0], dy = b[1] - a[1];
      const double d = std::sqrt(dx * dx + dy * dy) / rho, phi = std::atan2(dy, dx);
      const double al = gto::detail::mod2pi(a[2] - phi), be = gto::detail::mod2pi(b[2] - phi);
      if (d <= 2.01) continue;
      gto::DubinsPath<double> ref;
      double refLen = 0;
      bool nearLoop = false;
      for (int w = 0; w < gto::kDubinsWordCount; ++w) {
        double seg[3];
        if (!gto::dubinsWordSegments(static_cast<gto::DubinsWord>(w), d, al, be, seg)) continue;
        for (int k = 0; k < 3; ++k)
          if (gto::dubinsTurn(static_cast<gto::DubinsWord>(w), k) != 0) nearLoop = nearLoop || seg[k] > 2 * M_PI - 1e-3;
        const double len = seg[0] + seg[1] + seg[2];
        if (ref.valid && !(len < refLen)) continue;
        ref.valid = true;
        ref.word = static_cast<gto::DubinsWord>(w);
        for (int k = 0; k < 3; ++k) ref.seg[k] = seg[k];
        refLen = len;
      }
      if (nearLoop) {
        ++skipped;
        continue;
      }
      const auto p = gto::dubinsShortestPath(a, b, rho);
      ASSERT_TRUE(p.valid);
      EXPECT_EQ(p.word, ref.word);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(p.seg[k], ref.seg[k]);
      ++n;
    }
  }
  EXPECT_GE(n, 1000) << skipped;
}

}  // namespace
