// gto::sincos against the C library (computed in long double) over its documented range.
#include "gto/linalg/sincos.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "linalg/case.h"

namespace {

template <typename T>
void checkRange(double lo, double hi, double absTol, int n) {
  std::mt19937 rng(gto::test::kSeed);
  std::uniform_real_distribution<double> d(lo, hi);
  double worst = 0.0;
  for (int i = 0; i < n; ++i) {
    const T x = static_cast<T>(d(rng));
    T s, c;
    gto::sincos(x, &s, &c);
    const long double xs = static_cast<long double>(x);
    worst = std::max(worst, static_cast<double>(std::fabs(std::sin(xs) - s)));
    worst = std::max(worst, static_cast<double>(std::fabs(std::cos(xs) - c)));
  }
  EXPECT_LE(worst, absTol) << "range [" << lo << ", " << hi << "]";
}

TEST(SinCos, FloatWithinDocumentedRange) {
  const double ulp1 = std::numeric_limits<float>::epsilon();
  checkRange<float>(-4.0, 4.0, 2.0 * ulp1, 200000);
  checkRange<float>(-8192.0, 8192.0, 4.0 * ulp1, 200000);
}

TEST(SinCos, DoubleWithinDocumentedRange) {
  const double ulp1 = std::numeric_limits<double>::epsilon();
  checkRange<double>(-4.0, 4.0, 2.0 * ulp1, 200000);
  checkRange<double>(-1e6, 1e6, 4.0 * ulp1, 200000);
}

TEST(SinCos, TinyArgumentsKeepRelativeAccuracy) {
  for (double x : {1e-30, -3e-12, 7e-8, 1e-4}) {
    double s, c;
    gto::sincos(x, &s, &c);
    EXPECT_NEAR(s / std::sin(x), 1.0, 1e-15);
    EXPECT_DOUBLE_EQ(c, std::cos(x));
    float sf, cf;
    gto::sincos(static_cast<float>(x), &sf, &cf);
    EXPECT_NEAR(sf / std::sin(static_cast<float>(x)), 1.0f, 2e-7f);
  }
}

TEST(SinCos, QuadrantBoundariesAndSpecialValues) {
  for (int k = -8; k <= 8; ++k) {
    const double x = k * M_PI_2;
    double s, c;
    gto::sincos(x, &s, &c);
    EXPECT_NEAR(s, std::sin(x), 1e-15);
    EXPECT_NEAR(c, std::cos(x), 1e-15);
  }
  double s, c;
  gto::sincos(std::numeric_limits<double>::quiet_NaN(), &s, &c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
  gto::sincos(std::numeric_limits<double>::infinity(), &s, &c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
  // Out of range: still bounded, never NaN.
  gto::sincos(1e300, &s, &c);
  EXPECT_LE(std::fabs(s), 1.0);
  EXPECT_LE(std::fabs(c), 1.0);
}

}  // namespace
