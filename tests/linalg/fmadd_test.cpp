// gto::fmadd and the order of the sums built on it (detail::fusedSum). The kernel and the CPU
// backends take the same branches only if both sides fuse the same products in the same order;
// these tests pin that order on the host (the solver's GPU tests compare the device with it).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "gto/linalg/core.h"

namespace {

template <typename T>
class Fmadd : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(Fmadd, Scalars);

// (1 + e)(1 - e) - 1 = -e^2 exactly. Rounded twice, the product 1 - e^2 rounds to 1 and the
// result is 0; rounded once, it is -e^2. So this tells a fused multiply-add from a*b + c.
TYPED_TEST(Fmadd, RoundsOnce) {
  using T = TypeParam;
  const T e = std::ldexp(T(1), std::is_same<T, float>::value ? -13 : -27);
  volatile T a = T(1) + e, b = T(1) - e, c = T(-1);  // volatile: no constant folding
  EXPECT_EQ(gto::fmadd(T(a), T(b), T(c)), -e * e);
  const T product = a * b;  // -ffp-contract=off: rounded on its own
  EXPECT_EQ(product + c, T(0));
}

// Each product entry, dot and squared norm is the documented chain, bit for bit: the first
// product rounded, then each further term fused in, left to right.
TYPED_TEST(Fmadd, ProductsDotsAndNormsAreFusedChains) {
  using T = TypeParam;
  std::mt19937 gen(20261224);
  std::uniform_real_distribution<T> u(T(-2), T(2));
  for (int trial = 0; trial < 200; ++trial) {
    gto::Matrix<T, 2, 7> l;
    gto::Matrix<T, 7, 3> r;
    for (int k = 0; k < 14; ++k) l[k] = u(gen);
    for (int k = 0; k < 21; ++k) r[k] = u(gen);
    const gto::Matrix<T, 2, 3> p = l * r;
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 3; ++j) {
        T s = l(i, 0) * r(0, j);
        for (int k = 1; k < 7; ++k) s = gto::fmadd(l(i, k), r(k, j), s);
        EXPECT_EQ(p(i, j), s) << "entry (" << i << ", " << j << ")";
      }
    }
    gto::Vector<T, 4> x, y;
    for (int k = 0; k < 4; ++k) x[k] = u(gen), y[k] = u(gen);
    EXPECT_EQ(gto::dot(x, y),
              gto::fmadd(x[3], y[3], gto::fmadd(x[2], y[2], gto::fmadd(x[1], y[1], x[0] * y[0]))));
    gto::Vector<T, 2> v, w;
    for (int k = 0; k < 2; ++k) v[k] = u(gen), w[k] = u(gen);
    EXPECT_EQ(v.dot(w), gto::fmadd(v[1], w[1], v[0] * w[0]));
    gto::Vector<T, 3> z;
    for (int k = 0; k < 3; ++k) z[k] = u(gen);
    EXPECT_EQ(z.squaredNorm(), gto::fmadd(z[2], z[2], gto::fmadd(z[1], z[1], z[0] * z[0])));
    const gto::Matrix<T, 1, 1> one = gto::Matrix<T, 1, 1>(x[0]) * gto::Matrix<T, 1, 1>(y[0]);
    EXPECT_EQ(one(0, 0), x[0] * y[0]);
  }
}

}  // namespace
