// The bordered block-tridiagonal solver against a dense Eigen LU of the same matrix, on
// seeded random symmetric indefinite systems shaped like the collocation KKT.
#include "gto/colloc/block_tridiag.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

namespace {

constexpr int kB = 7;
using Block = gto::Matrix<double, kB, kB>;

template <int C0>
void checkAgainstDense() {
  std::mt19937_64 rng(424242);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int n : {1, 2, 3, 8, 17}) {
    std::vector<Block> D(n + 1), L(n + 1);
    std::vector<gto::Matrix<double, kB, 2>> rhs(n + 1);
    const int dim = (n + 1) * kB + 1;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(dim, dim);
    Eigen::VectorXd b(dim), border(dim);
    for (int k = 0; k <= n; ++k) {
      for (int i = 0; i < kB; ++i)
        for (int j = 0; j <= i; ++j) {
          // Symmetric, indefinite (random signs on a dominant diagonal).
          const double v = i == j ? (i % 2 ? -4.0 : 4.0) + U(rng) : U(rng);
          D[k](i, j) = v;
          D[k](j, i) = v;
        }
      for (int i = 0; i < kB; ++i)
        for (int j = 0; j < kB; ++j) L[k](i, j) = (k > 0 && j >= C0) ? U(rng) : 0.0;
      for (int i = 0; i < kB; ++i) {
        rhs[k](i, 0) = U(rng);
        rhs[k](i, 1) = U(rng);  // the border column
      }
    }
    const double corner = 5.0;
    for (int k = 0; k <= n; ++k)
      for (int i = 0; i < kB; ++i) {
        for (int j = 0; j < kB; ++j) {
          A(k * kB + i, k * kB + j) = D[k](i, j);
          if (k > 0) {
            A(k * kB + i, (k - 1) * kB + j) = L[k](i, j);
            A((k - 1) * kB + j, k * kB + i) = L[k](i, j);
          }
        }
        b(k * kB + i) = rhs[k](i, 0);
        A(k * kB + i, dim - 1) = rhs[k](i, 1);
        A(dim - 1, k * kB + i) = rhs[k](i, 1);
      }
    A(dim - 1, dim - 1) = corner;
    const double rh = 0.25;
    b(dim - 1) = rh;
    const Eigen::VectorXd ref = A.partialPivLu().solve(b);

    std::vector<gto::Lu<double, kB>> P(n + 1);
    ASSERT_TRUE((gto::BorderedBlockTridiag<double, kB, C0>::factor(n, D.data(), L.data(), P.data())));
    std::vector<gto::Matrix<double, kB, 2>> x = rhs;
    gto::BorderedBlockTridiag<double, kB, C0>::template solve<2>(n, L.data(), P.data(), x.data());
    // Border by its Schur complement, as the solver does.
    double s = corner, r = rh;
    for (int k = 0; k <= n; ++k)
      for (int i = 0; i < kB; ++i) {
        s -= rhs[k](i, 1) * x[k](i, 1);
        r -= rhs[k](i, 1) * x[k](i, 0);
      }
    const double xh = r / s;
    EXPECT_NEAR(xh, ref(dim - 1), 1e-10 * (1 + std::abs(ref(dim - 1))));
    for (int k = 0; k <= n; ++k)
      for (int i = 0; i < kB; ++i)
        EXPECT_NEAR(x[k](i, 0) - x[k](i, 1) * xh, ref(k * kB + i), 1e-10 * (1 + ref.cwiseAbs().maxCoeff()))
            << "C0 " << C0 << " n " << n << " block " << k << " row " << i;
  }
}

TEST(BorderedBlockTridiag, MatchesDenseSolve) { checkAgainstDense<0>(); }

// With the KKT's zero multiplier columns in L (C0 = 3), the reduced Schur complements.
TEST(BorderedBlockTridiag, MatchesDenseSolveWithZeroLeadingCouplingColumns) { checkAgainstDense<3>(); }

TEST(BorderedBlockTridiag, ReportsASingularPivotBlock) {
  std::vector<Block> D(3, Block::identity()), L(3, Block::zero());
  D[1] = Block::zero();  // block 1 (with L = 0) is singular
  std::vector<gto::Lu<double, kB>> P(3);
  EXPECT_FALSE((gto::BorderedBlockTridiag<double, kB>::factor(2, D.data(), L.data(), P.data())));
}

}  // namespace
