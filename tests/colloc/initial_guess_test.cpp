// Multi-start guesses: every pattern meets start and goal exactly, respects the turn-rate
// bound, ends on a branch of the goal heading, and the heading programs are what they say.
#include "gto/colloc/initial_guess.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace {

TEST(InitialGuess, EveryPatternMeetsStartGoalAndBounds) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const int n = 33;
  for (int trial = 0; trial < 300; ++trial) {
    const double r = 0.2 + 20 * U(rng), a = 2 * M_PI * U(rng);
    const double th0 = 2 * M_PI * U(rng) - M_PI, thg = 2 * M_PI * U(rng) - M_PI;
    const double gx = r * std::cos(a), gy = r * std::sin(a);
    for (int p = 0; p < gto::kMaxStarts; ++p) {
      std::vector<gto::Vector<double, 4>> w(n + 1);
      double h = 0;
      gto::guessKnots(static_cast<gto::GuessPattern>(p), n, th0, gx, gy, thg, 1.0, w.data(), &h);
      ASSERT_GT(h, 0.0);
      EXPECT_NEAR(w[0][0], 0.0, 1e-12);
      EXPECT_NEAR(w[0][1], 0.0, 1e-12);
      EXPECT_NEAR(w[0][2], th0, 1e-12);
      EXPECT_NEAR(w[n][0], gx, 1e-9);
      EXPECT_NEAR(w[n][1], gy, 1e-9);
      EXPECT_NEAR(std::remainder(w[n][2] - thg, 2 * M_PI), 0.0, 1e-9) << "pattern " << p;
      for (int k = 0; k <= n; ++k) {
        EXPECT_LE(std::abs(w[k][3]), 1.0 + 1e-12);
        EXPECT_TRUE(std::isfinite(w[k][0] + w[k][1] + w[k][2] + w[k][3]));
      }
    }
  }
}

TEST(InitialGuess, ProgramsHaveTheirShape) {
  gto::HeadingProgram<double> p;
  // Goal straight ahead with the same heading: LSL is (almost) a straight line.
  ASSERT_TRUE(gto::guessProgram(gto::GuessPattern::kLSL, 0.0, 10.0, 0.0, 0.0, &p));
  EXPECT_EQ(p.turn[0], 1);
  EXPECT_EQ(p.turn[1], 0);
  EXPECT_EQ(p.turn[2], 1);
  EXPECT_NEAR(p.len[0], 0.0, 1e-12);
  EXPECT_NEAR(p.len[1], 10.0, 1e-12);
  EXPECT_NEAR(p.len[2], 0.0, 1e-12);
  // CCC: the middle arc turns the other way and is longer than half a loop.
  ASSERT_TRUE(gto::guessProgram(gto::GuessPattern::kRLR, 0.0, 1.0, 0.5, 2.0, &p));
  EXPECT_EQ(p.turn[0], -1);
  EXPECT_EQ(p.turn[1], 1);
  EXPECT_EQ(p.turn[2], -1);
  EXPECT_GT(p.len[1], M_PI);
  // Heading bookkeeping: -a + b - c = 2 - 0 (mod 2 pi).
  EXPECT_NEAR(std::remainder(-p.len[0] + p.len[1] - p.len[2] - 2.0, 2 * M_PI), 0.0, 1e-12);
  EXPECT_FALSE(gto::guessProgram(gto::GuessPattern::kDirect, 0.0, 1.0, 0.0, 0.0, &p));
}

}  // namespace
