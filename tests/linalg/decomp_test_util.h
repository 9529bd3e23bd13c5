// Helpers shared by the decomposition and rotation host tests: gto matrices drawn from the
// generators of cases_decomp.h, comparisons with Eigen, and size sweeps 1..N (forEachSize)
// and over the factorization sizes (forEachSweepSize). The factorization tests compare with
// Eigen's dynamic-size types: one instantiation of Eigen's algorithms per scalar type instead
// of one per size keeps the test's compile time down.
#pragma once

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <type_traits>
#include <utility>

#include "gto/linalg/eigen.h"
#include "gto/linalg/matrix.h"
#include "linalg/case.h"
#include "linalg/cases_decomp.h"

namespace gto::test {

/// Eigen dynamic-size matrix of T.
template <typename T>
using MatX = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;

/// A gto matrix or expression as an Eigen dynamic-size matrix.
template <typename E, typename T, int R, int C>
MatX<T> toDynamic(const ExprBase<E, T, R, C>& e) {
  return MatX<T>(toEigen(e));
}

/// Largest |a_ij - b_ij| / max(1, |b_ij|): relative where entries are large, absolute near 0.
template <typename A, typename B>
double maxRelDiff(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  EXPECT_EQ(a.rows(), b.rows());
  EXPECT_EQ(a.cols(), b.cols());
  double worst = 0.0;
  for (int i = 0; i < a.rows(); ++i)
    for (int j = 0; j < a.cols(); ++j) {
      const double x = static_cast<double>(a(i, j)), y = static_cast<double>(b(i, j));
      const double d = std::abs(x - y) / std::max(1.0, std::abs(y));
      worst = std::isnan(d) ? HUGE_VAL : std::max(worst, d);
    }
  return worst;
}

/// Uniform random R x C matrix with entries in [-1, 1].
template <typename T, int R, int C>
Matrix<T, R, C> randomMatrix(std::mt19937& rng) {
  Matrix<T, R, C> m;
  fillUniform(rng, m.data(), R * C);
  return m;
}

/// Random strictly diagonally dominant N x N matrix (see fillDiagonallyDominant).
template <typename T, int N>
Matrix<T, N, N> randomDiagonallyDominant(std::mt19937& rng) {
  Matrix<T, N, N> m;
  fillDiagonallyDominant(rng, m.data(), N);
  return m;
}

/// Random SPD N x N matrix with eigenvalues in [1, ~N + 1] (see fillSpd).
template <typename T, int N>
Matrix<T, N, N> randomSpd(std::mt19937& rng) {
  Matrix<T, N, N> m;
  fillSpd(rng, m.data(), N);
  return m;
}

/// Random quasi-definite [H B^T; B -C] with K positive pivots (see fillQuasiDefinite).
template <typename T, int N, int K>
Matrix<T, N, N> randomQuasiDefinite(std::mt19937& rng) {
  Matrix<T, N, N> m;
  fillQuasiDefinite(rng, m.data(), N, K);
  return m;
}

/// Tolerance for comparisons of well-conditioned results with Eigen's, per scalar type.
template <typename T>
constexpr double decompTolerance() {
  return std::is_same_v<T, float> ? 2e-4 : 1e-11;
}

template <typename F, int... Is>
void forEachSizeImpl(F& f, std::integer_sequence<int, Is...>) {
  (f(std::integral_constant<int, Is + 1>{}), ...);
}

/// Calls f(std::integral_constant<int, N>{}) for N = 1..kMax: one instantiation per size.
template <int kMax, typename F>
void forEachSize(F&& f) {
  forEachSizeImpl(f, std::make_integer_sequence<int, kMax>{});
}

/// The factorization sweeps: forEachSize<16>, or with GTO_TEST_REDUCED_SIZES (see case.h)
/// N = 1, 2, 3, 5, 16 (one element; the smallest with a pivot choice and off-diagonal terms;
/// the smallest where rows 0, 1 and N-1 differ; odd, with K = 3 of 5 quasi-definite pivots;
/// the maximum).
template <typename F>
void forEachSweepSize(F&& f) {
#ifndef GTO_TEST_REDUCED_SIZES
  forEachSize<16>(f);
#else
  (f(std::integral_constant<int, 1>{}), f(std::integral_constant<int, 2>{}),
   f(std::integral_constant<int, 3>{}), f(std::integral_constant<int, 5>{}),
   f(std::integral_constant<int, 16>{}));
#endif
}

}  // namespace gto::test
