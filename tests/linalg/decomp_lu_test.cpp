// gto::Lu against Eigen's PartialPivLU: sizes 1..16 (a subset under GTO_TEST_REDUCED_SIZES),
// float and double, seeded random inputs; singular and NaN inputs must be reported, never
// turned into NaN results silently.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>
#include <utility>

#include "gto/linalg/lu.h"
#include "linalg/decomp_test_util.h"

namespace {

using gto::test::MatX;
using gto::test::maxRelDiff;
using gto::test::toDynamic;

// Compares every result of gto::Lu with Eigen's for one matrix.
template <typename T, int N>
void expectLuMatchesEigen(const gto::Matrix<T, N, N>& a, std::mt19937& rng, const char* what) {
  SCOPED_TRACE(::testing::Message() << what << " N=" << N);
  const MatX<T> ae = toDynamic(a);
  const Eigen::PartialPivLU<MatX<T>> ref(ae);
  // Forward error of a backward-stable solve: about N eps cond(A). (Not ref.rcond(): its
  // estimator trips g++'s -Wmaybe-uninitialized inside Eigen.)
  const MatX<double> ad = ae.template cast<double>();
  const double cond = ad.cwiseAbs().rowwise().sum().maxCoeff() *
                      ad.inverse().cwiseAbs().rowwise().sum().maxCoeff();
  const double tol = std::max(gto::test::decompTolerance<T>(), 20.0 * N * gto::Epsilon<T>::value * cond);
  const gto::Lu<T, N> lu(a);
  ASSERT_TRUE(lu.ok()) << "pivot ratio " << lu.pivotRatio();

  // Same pivot choices, so the same packed factors (up to rounding).
  MatX<T> pa = ae;
  for (int k = 0; k < N; ++k) pa.row(k).swap(pa.row(lu.pivot(k)));
  EXPECT_LT(maxRelDiff(MatX<T>(ref.permutationP() * ae), pa), 1e-30) << "pivot rows differ from Eigen's";
  EXPECT_LT(maxRelDiff(toDynamic(lu.packedLu()), ref.matrixLU()), tol);

  const gto::Vector<T, N> b = gto::test::randomMatrix<T, N, 1>(rng);
  const gto::Matrix<T, N, 3> b3 = gto::test::randomMatrix<T, N, 3>(rng);
  EXPECT_LT(maxRelDiff(toDynamic(lu.solve(b)), ref.solve(toDynamic(b))), tol);
  EXPECT_LT(maxRelDiff(toDynamic(lu.solve(b3)), ref.solve(toDynamic(b3))), tol);
  EXPECT_LT(maxRelDiff(toDynamic(lu.inverse()), ref.inverse()), tol);
  const double det = lu.determinant(), detRef = ref.determinant();
  EXPECT_LE(std::abs(det - detRef), tol * std::abs(detRef)) << det << " vs " << detRef;
}

template <typename T>
void sweepSizes() {
  std::mt19937 rng(gto::test::kSeed);
  gto::test::forEachSweepSize([&](auto n) {
    constexpr int N = decltype(n)::value;
    expectLuMatchesEigen<T, N>(gto::test::randomDiagonallyDominant<T, N>(rng), rng, "dominant");
    // Plain random matrices make partial pivoting actually swap rows.
    expectLuMatchesEigen<T, N>(gto::test::randomMatrix<T, N, N>(rng), rng, "random");
  });
}

TEST(Lu, MatchesEigenFloat) { sweepSizes<float>(); }
TEST(Lu, MatchesEigenDouble) { sweepSizes<double>(); }

template <typename T>
void expectSingularReported() {
  std::mt19937 rng(gto::test::kSeed + 1);
  gto::test::forEachSweepSize([&](auto n) {
    constexpr int N = decltype(n)::value;
    SCOPED_TRACE(::testing::Message() << "N=" << N);
    // All zero: det 0, status singular, solves finite.
    const gto::Lu<T, N> zero(gto::Matrix<T, N, N>::zero());
    EXPECT_EQ(zero.status(), gto::FactorStatus::kSingular);
    EXPECT_EQ(zero.determinant(), T(0));
    const auto x0 = zero.solve(gto::Vector<T, N>::constant(T(1)));
    for (int k = 0; k < N; ++k) EXPECT_TRUE(std::isfinite(x0[k]));
    if constexpr (N >= 2) {
      // Rank N-1: the last row is a combination of the first two.
      gto::Matrix<T, N, N> a = gto::test::randomDiagonallyDominant<T, N>(rng);
      for (int j = 0; j < N; ++j) a(N - 1, j) = T(0.5) * a(0, j) - T(2) * a(N > 2 ? 1 : 0, j);
      const gto::Lu<T, N> lu(a);
      EXPECT_FALSE(lu.ok()) << "pivot ratio " << lu.pivotRatio();
      // Hadamard: |det| <= prod ||row_i||; rounding leaves a few eps of that.
      double hadamard = 1.0;
      for (int i = 0; i < N; ++i) hadamard *= static_cast<double>(toDynamic(a).row(i).norm());
      EXPECT_LE(std::abs(lu.determinant()), 100.0 * N * gto::Epsilon<T>::value * hadamard);
    }
    // NaN input must fail the pivot test rather than pass NaN on as a result.
    gto::Matrix<T, N, N> bad = gto::Matrix<T, N, N>::identity();
    bad(N - 1, 0) = std::numeric_limits<T>::quiet_NaN();
    EXPECT_FALSE((gto::Lu<T, N>(bad).ok()));
  });
}

TEST(Lu, ReportsSingularFloat) { expectSingularReported<float>(); }
TEST(Lu, ReportsSingularDouble) { expectSingularReported<double>(); }

// The compact storage is the full factorization with 1 / u_kk on the diagonal: the same
// pivots, the same L and U off the diagonal, the same status, and solves equal to the last
// bit (both multiply by the same reciprocals), on random, rank-deficient and NaN inputs.
template <typename T, int N>
void expectCompactIsFullBitForBit(const gto::Matrix<T, N, N>& a, std::mt19937& rng, const char* what) {
  SCOPED_TRACE(::testing::Message() << what << " N=" << N);
  const gto::Lu<T, N> full(a);
  gto::Lu<T, N, gto::LuStorage::kCompact> compact;
  EXPECT_FALSE(compact.ok());  // not factored yet
  compact.storage() = a;
  compact.factorInPlace();
  EXPECT_EQ(compact.status(), full.status());
  for (int i = 0; i < N; ++i) {
    EXPECT_EQ(compact.pivot(i), full.pivot(i));
    for (int j = 0; j < N; ++j) {
      const T u = full.packedLu()(i, j);
      const T expect = i != j ? u : (u != T(0) ? T(1) / u : T(0));
      const T got = compact.packedLu()(i, j);
      if (std::isnan(expect))
        EXPECT_TRUE(std::isnan(got)) << i << ", " << j;
      else
        EXPECT_EQ(got, expect) << i << ", " << j;
    }
  }
  const gto::Matrix<T, N, 2> b = gto::test::randomMatrix<T, N, 2>(rng);
  const gto::Matrix<T, N, 2> xf = full.solve(b), xc = compact.solve(b);
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < 2; ++j) {
      if (std::isnan(xf(i, j)))
        EXPECT_TRUE(std::isnan(xc(i, j)));
      else
        EXPECT_EQ(xc(i, j), xf(i, j)) << i << ", " << j;
    }
  // perm() is the pivots' swaps applied to the identity, and solveGathered(), reading b in
  // that order, gives solve()'s bits, for both storages.
  int order[N];
  for (int i = 0; i < N; ++i) order[i] = i;
  for (int k = 0; k < N; ++k) std::swap(order[k], order[full.pivot(k)]);
  for (int i = 0; i < N; ++i) {
    EXPECT_EQ(full.perm(i), order[i]) << i;
    EXPECT_EQ(compact.perm(i), order[i]) << i;
  }
  const gto::Vector<T, N> gf = full.solveGathered([&](int i) { return b(i, 1); });
  const gto::Vector<T, N> gc = compact.solveGathered([&](int i) { return b(i, 1); });
  for (int i = 0; i < N; ++i) {
    if (std::isnan(xf(i, 1))) {
      EXPECT_TRUE(std::isnan(gf[i]) && std::isnan(gc[i])) << i;
    } else {
      EXPECT_EQ(gf[i], xf(i, 1)) << i;
      EXPECT_EQ(gc[i], xc(i, 1)) << i;
    }
  }
}

// perm() against a permutation known in advance: for A with A(i, s(i)) = 1, partial pivoting
// takes at step k the row holding column k's 1, so P A = I and row k of P A is row s^-1(k).
TEST(Lu, PermOfAPermutationMatrixIsItsInverse) {
  constexpr int N = 11;  // past 8: the 64-bit word
  const int s[N] = {3, 7, 0, 10, 1, 9, 4, 2, 8, 6, 5};
  gto::Matrix<double, N, N> a = gto::Matrix<double, N, N>::zero();
  for (int i = 0; i < N; ++i) a(i, s[i]) = 1.0;
  const gto::Lu<double, N> lu(a);
  ASSERT_TRUE(lu.ok());
  for (int k = 0; k < N; ++k) EXPECT_EQ(s[lu.perm(k)], k) << k;
  gto::Vector<double, N> b;
  for (int i = 0; i < N; ++i) b[i] = 1.5 + i;
  // A x = b with A a permutation: x(s(i)) = b(i).
  const gto::Vector<double, N> x = lu.solveGathered([&](int i) { return b[i]; });
  for (int i = 0; i < N; ++i) EXPECT_EQ(x[s[i]], b[i]) << i;
}

template <typename T>
void sweepCompact() {
  std::mt19937 rng(gto::test::kSeed + 2);
  gto::test::forEachSweepSize([&](auto n) {
    constexpr int N = decltype(n)::value;
    expectCompactIsFullBitForBit<T, N>(gto::test::randomMatrix<T, N, N>(rng), rng, "random");
    if constexpr (N >= 2) {
      gto::Matrix<T, N, N> a = gto::test::randomMatrix<T, N, N>(rng);
      for (int j = 0; j < N; ++j) a(N - 1, j) = T(0.5) * a(0, j) - T(2) * a(1, j);
      expectCompactIsFullBitForBit<T, N>(a, rng, "rank N-1");
    }
    expectCompactIsFullBitForBit<T, N>(gto::Matrix<T, N, N>::zero(), rng, "zero");
    gto::Matrix<T, N, N> bad = gto::test::randomMatrix<T, N, N>(rng);
    bad(N - 1, 0) = std::numeric_limits<T>::quiet_NaN();
    expectCompactIsFullBitForBit<T, N>(bad, rng, "NaN");
  });
}

TEST(Lu, CompactStorageIsTheFullFactorBitForBitFloat) { sweepCompact<float>(); }
TEST(Lu, CompactStorageIsTheFullFactorBitForBitDouble) { sweepCompact<double>(); }

// What compact storage is for: the 7 x 7 factors of the Dubins kernel's shared workspace.
TEST(Lu, CompactStorageDropsTheReciprocalsRatioAndParity) {
  // Factors, pivots, status, the composed permutation (4 bytes; double pads to 8).
  EXPECT_EQ(sizeof(gto::Lu<float, 7, gto::LuStorage::kCompact>), 49 * 4 + 7 + 1 + 4u);
  EXPECT_EQ(sizeof(gto::Lu<double, 7, gto::LuStorage::kCompact>), 49 * 8 + 7 + 1 + 8u);
  EXPECT_EQ(sizeof(gto::Lu<float, 7>), 244u);
}

TEST(Lu, TightToleranceFlagsIllConditioned) {
  // diag(1, 1e-9): fine for the default tolerance in double, flagged at relTol 1e-6.
  gto::Matrix<double, 2, 2> a = gto::Matrix<double, 2, 2>::identity();
  a(1, 1) = 1e-9;
  EXPECT_TRUE((gto::Lu<double, 2>(a).ok()));
  const gto::Lu<double, 2> strict(a, 1e-6);
  EXPECT_EQ(strict.status(), gto::FactorStatus::kSingular);
  EXPECT_DOUBLE_EQ(strict.pivotRatio(), 1e-9);
  EXPECT_DOUBLE_EQ(strict.determinant(), 1e-9);
}

TEST(Lu, DeterminantSignFollowsSwaps) {
  // A permutation matrix with one transposition: det -1; the identity: +1.
  gto::Matrix<double, 3, 3> p = gto::Matrix<double, 3, 3>::zero();
  p(0, 1) = p(1, 0) = p(2, 2) = 1.0;
  EXPECT_DOUBLE_EQ((gto::Lu<double, 3>(p).determinant()), -1.0);
  EXPECT_DOUBLE_EQ((gto::Lu<double, 3>(gto::Matrix<double, 3, 3>::identity()).determinant()), 1.0);
}

}  // namespace
