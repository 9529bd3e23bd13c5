// Host tests of gto/linalg's core that are not Eigen comparisons: layout guarantees, the
// comma initializer's under-fill check, noalias semantics, Eigen conversions, constructors.
#include <gtest/gtest.h>

#include <type_traits>

#include "gto/linalg.h"
#include "gto/linalg/eigen.h"

namespace {

using gto::Matrix;
using gto::Vector;

template <typename M>
constexpr bool isPlainStorage() {
  return std::is_standard_layout<M>::value && std::is_trivially_copyable<M>::value &&
         std::is_trivially_default_constructible<M>::value &&
         sizeof(M) == sizeof(typename M::Scalar) * M::kSize;
}
static_assert(isPlainStorage<Matrix<float, 1, 1>>(), "Matrix must be plain storage");
static_assert(isPlainStorage<Matrix<float, 3, 3>>(), "Matrix must be plain storage");
static_assert(isPlainStorage<Matrix<double, 12, 7>>(), "Matrix must be plain storage");
static_assert(isPlainStorage<Vector<double, 16>>(), "Matrix must be plain storage");
static_assert(std::is_empty<gto::ExprBase<Matrix<float, 2, 2>, float, 2, 2>>::value,
              "the CRTP base must hold no data");
// Expressions hold leaf matrices by reference: a sum of two matrices is two pointers.
static_assert(sizeof(Matrix<float, 4, 4>() + Matrix<float, 4, 4>()) == 2 * sizeof(void*),
              "a node must hold leaf matrices by reference");
static_assert(std::is_same<decltype(gto::sqrt(2.0f)), float>::value, "gto::sqrt(float) is float");
static_assert(std::is_same<decltype(gto::sqrt(2.0)), double>::value, "gto::sqrt(double) is double");
static_assert(gto::detail::IsWritable<decltype(std::declval<Matrix<float, 3, 3>&>().block<0, 0, 2, 2>())>::value,
              "a block of a matrix is writable");
static_assert(!gto::detail::IsWritable<decltype(std::declval<const Matrix<float, 3, 3>&>().block<0, 0, 2, 2>())>::value,
              "a block of a const matrix is read-only");

TEST(LinalgCoreStatic, ConstructorsFromScalars) {
  const Vector<float, 3> v(1, 2.0, 3.0f);
  EXPECT_EQ(v[0], 1.0f);
  EXPECT_EQ(v[2], 3.0f);
  const Matrix<double, 2, 2> m{1, 2, 3, 4};
  EXPECT_EQ((m.me<1, 0>()), 3.0);
  const Matrix<double, 1, 1> s(5.0);
  EXPECT_EQ(s[0], 5.0);
}

TEST(LinalgCoreStatic, CommaInitializerFinished) {
  const auto m = (Matrix<float, 2, 3>() << 1, 2, 3, 4, 5, 6).finished();
  EXPECT_EQ((m.me<0, 2>()), 3.0f);
  EXPECT_EQ((m.me<1, 0>()), 4.0f);
  Matrix<float, 3, 3> z = Matrix<float, 3, 3>::zero();
  z.row<1>() << 7, 8, 9;
  EXPECT_EQ((z.me<1, 2>()), 9.0f);
  EXPECT_EQ((z.me<2, 2>()), 0.0f);
}

void underFillMatrix() {
  Matrix<float, 2, 2> m;
  m << 1, 2, 3;
}
void underFillVector() {
  Matrix<double, 3, 1> v;
  v << 1;
}

TEST(LinalgCoreStaticDeathTest, CommaInitializerUnderFillAborts) {
  EXPECT_DEATH(underFillMatrix(), "under-fill");
  EXPECT_DEATH(underFillVector(), "1 of 3");
}

TEST(LinalgCoreStatic, NoAliasSkipsTheTemporary) {
  Matrix<double, 2, 2> a(1, 2, 3, 4);
  Matrix<double, 2, 2> safe = a;
  safe = safe * safe;  // through a temporary: the true square
  EXPECT_EQ((safe.me<0, 0>()), 7.0);
  EXPECT_EQ((safe.me<1, 1>()), 22.0);
  Matrix<double, 2, 2> raw = a;
  raw.noalias() = raw * raw;  // reads entries it has already overwritten
  EXPECT_EQ((raw.me<0, 0>()), 7.0);
  EXPECT_NE((raw.me<1, 1>()), 22.0);
}

TEST(LinalgCoreStatic, EigenRoundTrip) {
  Matrix<double, 3, 4> m;
  for (int k = 0; k < 12; ++k) m[k] = 0.5 * k - 2.0;
  const Eigen::Matrix<double, 3, 4> e = gto::toEigen(m);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) EXPECT_EQ(e(i, j), m(i, j));
  const Matrix<double, 3, 4> back = gto::fromEigen(e);
  for (int k = 0; k < 12; ++k) EXPECT_EQ(back[k], m[k]);
  const Eigen::Matrix<float, 1, 3> row = gto::toEigen(Matrix<float, 1, 3>(1, 2, 3) * 2.0f);
  EXPECT_EQ(row(0, 2), 6.0f);
  const Matrix<float, 4, 1> col = gto::fromEigen(Eigen::Vector4f(1, 2, 3, 4) * 2.0f);
  EXPECT_EQ(col[3], 8.0f);
}

TEST(LinalgCoreStatic, CastChangesTheScalar) {
  const Matrix<float, 2, 2> f(1.5f, 2, 3, 4);
  const Matrix<double, 2, 2> d = f.cast<double>() * 2.0;
  EXPECT_EQ((d.me<0, 0>()), 3.0);
}

}  // namespace
