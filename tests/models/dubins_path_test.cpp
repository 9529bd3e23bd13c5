// The analytic Dubins path against OMPL's DubinsStateSpace (where OMPL answers) and against
// RK4 integration of its own controls (everywhere, including pairs on which OMPL aborts).
#include "gto/models/dubins_path.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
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

}  // namespace
