// DubinsCarSpace: OMPL's own sanity checks, distances against OMPL's DubinsStateSpace (in a
// child process, where it answers), interpolated paths driven as a car, the OMPL-NOTES.md
// pair on which OMPL aborts, and the collision-check resolution.
#include "gto/steer/dubins_space.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include <ompl/base/ScopedState.h>

#include "models/ompl_reference.h"
#include "steer/steer_test_util.h"

namespace {

using gto::steer::DubinsCarSpace;
using gto::steer::Pose;
namespace ob = ompl::base;

std::shared_ptr<DubinsCarSpace> makeSpace(double rho, double lo, double hi) {
  auto space = std::make_shared<DubinsCarSpace>(rho);
  ob::RealVectorBounds b(2);
  b.setLow(lo);
  b.setHigh(hi);
  space->setBounds(b);
  space->setup();
  return space;
}

/// An owned state of space set to p.
struct PoseState {
  PoseState(const std::shared_ptr<DubinsCarSpace>& sp, const Pose& p) : space(sp), state(sp->allocState()) {
    auto* s = state->as<ob::SE2StateSpace::StateType>();
    s->setXY(p[0], p[1]);
    s->setYaw(p[2]);
  }
  ~PoseState() { space->freeState(state); }
  PoseState(const PoseState&) = delete;
  PoseState& operator=(const PoseState&) = delete;
  std::shared_ptr<DubinsCarSpace> space;
  ob::State* state;
};

double angleDiff(double a, double b) { return std::remainder(a - b, 2.0 * M_PI); }

std::vector<gto::test::PosePair> randomPairs(int n, double half, double rho, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-half, half), near(-2 * rho, 2 * rho), yaw(-M_PI, M_PI);
  std::vector<gto::test::PosePair> pairs(n);
  for (int i = 0; i < n; ++i) {
    pairs[i].a = {pos(rng), pos(rng), yaw(rng)};
    // A third close pairs (CCC words, loops), the rest anywhere.
    if (i % 3 == 0)
      pairs[i].b = {pairs[i].a[0] + near(rng), pairs[i].a[1] + near(rng), yaw(rng)};
    else
      pairs[i].b = {pos(rng), pos(rng), yaw(rng)};
  }
  return pairs;
}

TEST(DubinsCarSpace, PassesOmplSanityChecks) {
  // StateSpace::sanityChecks(): distances to self, bounds, serialization, the distance bound
  // (our getMaximumExtent), interpolation ends and continued interpolation with aliasing.
  for (double rho : {2.0, 5.0, 0.3}) {
    gto::test::reseedOmpl(gto::test::kSteerSeed);
    auto space = makeSpace(rho, 0.0, 30.0);
    EXPECT_NO_THROW(space->sanityChecks()) << "rho " << rho;
    EXPECT_FALSE(space->isMetricSpace());
    EXPECT_FALSE(space->hasSymmetricDistance());
    EXPECT_FALSE(space->hasSymmetricInterpolate());
  }
}

TEST(DubinsCarSpace, DistanceMatchesOmplWhereOmplAnswersAndOurPathEverywhere) {
  const double rho = 2.0;
  auto space = makeSpace(rho, -50, 50);
  auto pairs = randomPairs(600, 50, rho, gto::test::kSteerSeed);
  const auto ref = gto::test::omplDubinsDistances(pairs, rho);
  int compared = 0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    PoseState a(space, pairs[i].a), b(space, pairs[i].b);
    const double d = space->distance(a.state, b.state);
    const auto path = gto::steer::analyticDubinsPath(pairs[i].a, pairs[i].b, rho);
    ASSERT_TRUE(path.valid);
    EXPECT_EQ(d, path.length()) << i;
    // On generic pairs the repair changes nothing.
    const auto raw = gto::dubinsShortestPath(gto::Vector<double, 3>(pairs[i].a[0], pairs[i].a[1], pairs[i].a[2]),
                                             gto::Vector<double, 3>(pairs[i].b[0], pairs[i].b[1], pairs[i].b[2]), rho);
    EXPECT_EQ(d, raw.length()) << i;
    if (!ref[i]) continue;
    ++compared;
    EXPECT_NEAR(d, *ref[i], 1e-8 * std::max(1.0, *ref[i])) << "pair " << i;
  }
  EXPECT_GE(compared, 590);  // OMPL aborts on a few pairs at most
}

TEST(DubinsCarSpace, InterpolatedPathDrivenAsACarReachesTheGoal) {
  // Sample interpolate() at M + 1 fractions and drive a car through the samples: between
  // consecutive samples it moves Delta s = L / M at a constant turn rate given by the
  // heading change (an exact arc, as every Dubins segment is). The car must stay on the
  // sampled positions, never turn tighter than rho, and end at the goal pose. Consecutive
  // samples must also be Delta s apart in the space's own distance (sub-paths of shortest
  // paths are shortest).
  const double rho = 2.0;
  const int m = 2000;
  auto space = makeSpace(rho, -50, 50);
  for (const auto& pp : randomPairs(60, 20, rho, gto::test::kSteerSeed + 1)) {
    PoseState a(space, pp.a), b(space, pp.b), s0(space, pp.a), s1(space, pp.a);
    const double len = space->distance(a.state, b.state);
    const double ds = len / m;
    double x = pp.a[0], y = pp.a[1], th = pp.a[2];
    space->interpolate(a.state, b.state, 0.0, s0.state);
    double maxPosErr = 0;
    for (int k = 1; k <= m; ++k) {
      space->interpolate(a.state, b.state, double(k) / m, s1.state);
      const Pose p0 = DubinsCarSpace::pose(s0.state), p1 = DubinsCarSpace::pose(s1.state);
      const double dth = angleDiff(p1[2], p0[2]);
      ASSERT_LE(std::abs(dth), ds / rho * (1 + 1e-9) + 1e-12) << "turns tighter than rho";
      // Exact arc of length ds and turn dth from the car's own state.
      const double half = 0.5 * dth;
      const double chord = std::abs(half) < 1e-12 ? ds : ds * std::sin(half) / half;
      x += chord * std::cos(th + half);
      y += chord * std::sin(th + half);
      th += dth;
      maxPosErr = std::max(maxPosErr, std::hypot(x - p1[0], y - p1[1]));
      if (k % 97 == 0) {
        EXPECT_NEAR(space->distance(s0.state, s1.state), ds, 1e-9 * std::max(1.0, len));
      }
      space->copyState(s0.state, s1.state);
    }
    // A sample interval that spans a segment switch is not one arc: O(ds^2 / rho) there.
    EXPECT_LT(maxPosErr, 4 * ds * ds / rho + 1e-9 * len);
    EXPECT_NEAR(x, pp.b[0], 4 * ds * ds / rho + 1e-9 * len);
    EXPECT_NEAR(y, pp.b[1], 4 * ds * ds / rho + 1e-9 * len);
    EXPECT_NEAR(angleDiff(th, pp.b[2]), 0.0, 1e-9);
  }
}

TEST(DubinsCarSpace, PairsOnOneTurningCircleAreOneArc) {
  // The goal after an arc of phi from the start, left or right: the distance is rho phi.
  // dubinsShortestPath alone adds a 2 pi rho loop on some of these (its LSL split is
  // atan2(0, 0) there); every state interpolated on an arc of a path is such a pair.
  const double rho = 2.0;
  int n = 0, rawWrong = 0;
  for (double th0 = -3.0; th0 < 3.0; th0 += 0.37)
    for (double phi = 1e-4; phi < 6.2; phi *= 1.7)
      for (int side : {-1, 1}) {
        const double cx = 3 - side * rho * std::sin(th0), cy = 4 + side * rho * std::cos(th0);
        const double th1 = th0 + side * phi;
        const Pose a{3, 4, th0}, b{cx + side * rho * std::sin(th1), cy - side * rho * std::cos(th1), th1};
        EXPECT_NEAR(gto::steer::analyticDubinsPath(a, b, rho).length(), rho * phi, 1e-9) << th0 << " " << phi;
        const double raw = gto::dubinsShortestPath(gto::Vector<double, 3>(a[0], a[1], a[2]),
                                                   gto::Vector<double, 3>(b[0], b[1], b[2]), rho)
                               .length();
        rawWrong += std::abs(raw - rho * phi) > 1e-9 ? 1 : 0;
        ++n;
      }
  RecordProperty("pairs", n);
  RecordProperty("dubinsShortestPath_loops", rawWrong);
}

TEST(DubinsCarSpace, OmplAbortReproducerIsAnsweredExactly) {
  // OMPL-NOTES.md: OMPL 1.5.2's DubinsStateSpace::distance aborts on this pair (rho = 5).
  const double rho = 5.0;
  auto space = makeSpace(rho, -100, 100);
  const Pose pa{8.4364326567969705, 72.634337283973878, -2.072586958375032};
  const Pose pb{-30.276581098735246, 2.0712486906542864, -2.0696425265471046};
  PoseState a(space, pa), b(space, pb), s(space, pa);
  const double d = space->distance(a.state, b.state);
  ASSERT_TRUE(std::isfinite(d));
  // Nearly parallel headings 80 m apart: just above the straight-line distance.
  const double straight = std::hypot(pb[0] - pa[0], pb[1] - pa[1]);
  EXPECT_GE(d, straight);
  EXPECT_LT(d, straight + 0.1);
  // The path ends at the goal and interpolation walks it.
  const auto path = gto::steer::analyticDubinsPath(pa, pb, rho);
  const auto end = gto::dubinsPoseAt(path, gto::Vector<double, 3>(pa[0], pa[1], pa[2]), path.length());
  EXPECT_NEAR(end[0], pb[0], 1e-9);
  EXPECT_NEAR(end[1], pb[1], 1e-9);
  EXPECT_NEAR(angleDiff(end[2], pb[2]), 0.0, 1e-12);
  for (double t : {0.25, 0.5, 0.999999}) {
    space->interpolate(a.state, b.state, t, s.state);
    EXPECT_NEAR(space->distance(a.state, s.state), t * d, 1e-9 * d) << t;
  }
  EXPECT_GE(space->validSegmentCount(a.state, b.state), 1u);
}

TEST(DubinsCarSpace, ValidSegmentCountFollowsTheDubinsLength) {
  const double rho = 2.0;
  auto space = makeSpace(rho, 0, 30);
  // Goal 0.5 m behind the start, same heading: a loop of about 2 pi rho, while SE(2)'s own
  // distance is tiny.
  PoseState a(space, {10, 10, 0}), b(space, {9.5, 10, 0});
  const double len = space->distance(a.state, b.state);
  EXPECT_GT(len, 2 * M_PI * rho);
  const double seg = space->getLongestValidSegmentLength();
  ASSERT_GT(seg, 0);
  const unsigned expected = space->getValidSegmentCountFactor() * static_cast<unsigned>(std::ceil(len / seg));
  EXPECT_EQ(space->validSegmentCount(a.state, b.state), expected);
  ob::SE2StateSpace plain;
  plain.setBounds(space->getBounds());
  plain.setup();
  EXPECT_LT(plain.validSegmentCount(a.state, b.state) * 4, expected);  // what OMPL 1.5 would check
}

TEST(DubinsCarSpace, EqualAndNonFinitePosesAreHandled) {
  const double rho = 2.0;
  auto space = makeSpace(rho, 0, 30);
  PoseState a(space, {10, 10, 1.0});
  EXPECT_EQ(space->distance(a.state, a.state), 0.0);
  // 1e-13 m behind: roundoff, not a 2 pi rho loop.
  PoseState behind(space, {10 - 1e-13 * std::cos(1.0), 10 - 1e-13 * std::sin(1.0), 1.0});
  EXPECT_LT(space->distance(a.state, behind.state), 1e-12);
  // 1e-6 m behind is a real pose: the loop.
  PoseState farther(space, {10 - 1e-6 * std::cos(1.0), 10 - 1e-6 * std::sin(1.0), 1.0});
  EXPECT_GT(space->distance(a.state, farther.state), 2 * M_PI * rho);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  PoseState bad(space, {nan, 10, 0}), out(space, {0, 0, 0});
  EXPECT_EQ(space->distance(a.state, bad.state), std::numeric_limits<double>::infinity());
  space->interpolate(a.state, bad.state, 0.5, out.state);
  EXPECT_TRUE(space->equalStates(out.state, a.state));
  EXPECT_EQ(space->validSegmentCount(a.state, bad.state), space->getValidSegmentCountFactor());
  // Aliased output (from == state) at an inner fraction.
  PoseState b(space, {20, 12, -2.0}), c(space, {10, 10, 1.0});
  space->interpolate(a.state, b.state, 0.4, out.state);
  space->interpolate(c.state, b.state, 0.4, c.state);
  EXPECT_TRUE(space->equalStates(out.state, c.state));
  EXPECT_TRUE(space->satisfiesBounds(out.state));
}

TEST(DubinsCarSpace, RejectsBadCarParameters) {
  EXPECT_THROW(DubinsCarSpace(0.0), std::invalid_argument);
  EXPECT_THROW(DubinsCarSpace(-1.0), std::invalid_argument);
  EXPECT_THROW(DubinsCarSpace(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  EXPECT_THROW(DubinsCarSpace(1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(DubinsCarSpace(1.0, std::numeric_limits<double>::infinity()), std::invalid_argument);
}

}  // namespace
