// gto::Llt and gto::Ldlt against Eigen's LLT and LDLT: sizes 1..16 (a subset under
// GTO_TEST_REDUCED_SIZES), float and double, seeded random SPD and quasi-definite inputs;
// non-SPD and singular inputs reported as failures.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>

#include "gto/linalg/cholesky.h"
#include "linalg/decomp_test_util.h"

namespace {

using gto::test::MatX;
using gto::test::maxRelDiff;
using gto::test::toDynamic;

template <typename T, int N>
void expectLltMatchesEigen(const gto::Matrix<T, N, N>& a, std::mt19937& rng) {
  SCOPED_TRACE(::testing::Message() << "N=" << N);
  const double tol = gto::test::decompTolerance<T>();
  const MatX<T> ae = toDynamic(a);
  const Eigen::LLT<MatX<T>> ref(ae);
  ASSERT_EQ(ref.info(), Eigen::Success);
  const gto::Llt<T, N> llt(a);
  ASSERT_TRUE(llt.ok());
  EXPECT_LT(maxRelDiff(toDynamic(llt.matrixL()), MatX<T>(ref.matrixL())), tol);
  const gto::Matrix<T, N, 2> b = gto::test::randomMatrix<T, N, 2>(rng);
  EXPECT_LT(maxRelDiff(toDynamic(llt.solve(b)), ref.solve(toDynamic(b))), tol);
}

template <typename T, int N>
void expectLdltMatchesEigen(const gto::Matrix<T, N, N>& a, int negatives, std::mt19937& rng) {
  SCOPED_TRACE(::testing::Message() << "N=" << N << " negatives=" << negatives);
  const double tol = gto::test::decompTolerance<T>();
  const MatX<T> ae = toDynamic(a);
  const gto::Ldlt<T, N> ldlt(a);
  ASSERT_TRUE(ldlt.ok());
  EXPECT_EQ(ldlt.negativePivots(), negatives);
  // Eigen's LDLT pivots, so its factors differ from ours: compare the reconstruction and
  // the solves instead.
  const MatX<T> l = toDynamic(ldlt.matrixL());
  const Eigen::Matrix<T, Eigen::Dynamic, 1> d = toDynamic(ldlt.vectorD());
  EXPECT_LT(maxRelDiff(MatX<T>(l * d.asDiagonal() * l.transpose()), ae), tol);
  const gto::Matrix<T, N, 2> b = gto::test::randomMatrix<T, N, 2>(rng);
  const Eigen::LDLT<MatX<T>> ref(ae);
  ASSERT_EQ(ref.info(), Eigen::Success);
  EXPECT_LT(maxRelDiff(toDynamic(ldlt.solve(b)), ref.solve(toDynamic(b))), tol);
}

template <typename T>
void sweepSizes() {
  std::mt19937 rng(gto::test::kSeed);
  gto::test::forEachSweepSize([&](auto n) {
    constexpr int N = decltype(n)::value;
    const gto::Matrix<T, N, N> spd = gto::test::randomSpd<T, N>(rng);
    expectLltMatchesEigen<T, N>(spd, rng);
    expectLdltMatchesEigen<T, N>(spd, 0, rng);
    if constexpr (N >= 2) {
      constexpr int K = (N + 1) / 2;
      expectLdltMatchesEigen<T, N>(gto::test::randomQuasiDefinite<T, N, K>(rng), N - K, rng);
      // Quasi-definite is indefinite: LLT must refuse it.
      EXPECT_EQ((gto::Llt<T, N>(gto::test::randomQuasiDefinite<T, N, K>(rng)).status()),
                gto::FactorStatus::kNotPositiveDefinite);
    }
    // Negative definite: LDLT works (all pivots negative), LLT fails.
    gto::Matrix<T, N, N> neg = spd;
    for (int k = 0; k < N * N; ++k) neg[k] = -neg[k];
    expectLdltMatchesEigen<T, N>(neg, N, rng);
    EXPECT_FALSE((gto::Llt<T, N>(neg).ok()));
  });
}

TEST(CholeskyLlt, AndLdltMatchEigenFloat) { sweepSizes<float>(); }
TEST(CholeskyLlt, AndLdltMatchEigenDouble) { sweepSizes<double>(); }

template <typename T>
void expectFailuresReported() {
  std::mt19937 rng(gto::test::kSeed + 2);
  gto::test::forEachSweepSize([&](auto n) {
    constexpr int N = decltype(n)::value;
    SCOPED_TRACE(::testing::Message() << "N=" << N);
    // Zero matrix: no positive pivot, no nonzero pivot; solves stay finite.
    const gto::Llt<T, N> llt0(gto::Matrix<T, N, N>::zero());
    const gto::Ldlt<T, N> ldlt0(gto::Matrix<T, N, N>::zero());
    EXPECT_EQ(llt0.status(), gto::FactorStatus::kNotPositiveDefinite);
    EXPECT_EQ(ldlt0.status(), gto::FactorStatus::kSingular);
    const auto one = gto::Vector<T, N>::constant(T(1));
    const auto x1 = llt0.solve(one), x2 = ldlt0.solve(one);
    for (int k = 0; k < N; ++k) EXPECT_TRUE(std::isfinite(x1[k]) && std::isfinite(x2[k]));
    // Rank-deficient PSD (v v^T added to a singular block): both must say so, not return
    // a factor that is all rounding error.
    if constexpr (N >= 2) {
      gto::Matrix<T, N, N> psd = gto::test::randomSpd<T, N>(rng);
      for (int j = 0; j < N; ++j) psd(N - 1, j) = psd(j, N - 1) = psd(0, j);
      psd(N - 1, N - 1) = psd(0, 0);  // rows 0 and N-1 equal: singular PSD
      EXPECT_FALSE((gto::Llt<T, N>(psd).ok()));
      EXPECT_FALSE((gto::Ldlt<T, N>(psd).ok()));
    }
    // A negative diagonal entry somewhere: LLT fails at that pivot.
    gto::Matrix<T, N, N> a = gto::test::randomSpd<T, N>(rng);
    a(N / 2, N / 2) = -T(1);
    EXPECT_FALSE((gto::Llt<T, N>(a).ok()));
    // NaN input: both fail instead of passing NaN on.
    gto::Matrix<T, N, N> bad = gto::Matrix<T, N, N>::identity();
    bad(N - 1, N - 1) = std::numeric_limits<T>::quiet_NaN();
    EXPECT_FALSE((gto::Llt<T, N>(bad).ok()));
    EXPECT_FALSE((gto::Ldlt<T, N>(bad).ok()));
  });
}

TEST(CholeskyLlt, AndLdltReportFailureFloat) { expectFailuresReported<float>(); }
TEST(CholeskyLlt, AndLdltReportFailureDouble) { expectFailuresReported<double>(); }

TEST(CholeskyLdlt, ReadsOnlyTheLowerTriangle) {
  std::mt19937 rng(gto::test::kSeed + 3);
  gto::Matrix<double, 5, 5> a = gto::test::randomSpd<double, 5>(rng), garbage = a;
  for (int i = 0; i < 5; ++i)
    for (int j = i + 1; j < 5; ++j) garbage(i, j) = 1e6;
  const auto b = gto::test::randomMatrix<double, 5, 1>(rng);
  EXPECT_LT(maxRelDiff(toDynamic(gto::Ldlt<double, 5>(garbage).solve(b)),
                       toDynamic(gto::Ldlt<double, 5>(a).solve(b))), 0.0 + 1e-300);
  EXPECT_LT(maxRelDiff(toDynamic(gto::Llt<double, 5>(garbage).solve(b)),
                       toDynamic(gto::Llt<double, 5>(a).solve(b))), 1e-300);
}

}  // namespace
