/// @file
/// Llt<T, N> (A = L L^T) and Ldlt<T, N> (A = L D L^T, no pivoting): fixed-size Cholesky
/// factorizations of symmetric matrices for host and device, with a status on failure.
#pragma once

#include "gto/config.h"
#include "gto/linalg/factor_common.h"
#include "gto/linalg/matrix.h"
#include "gto/linalg/scalar_math.h"

namespace gto {

/// Cholesky factorization A = L L^T of a symmetric positive definite N x N matrix.
/// Reads only the lower triangle of A (like Eigen's LLT<..., Lower>).
/// Fails with kNotPositiveDefinite when a pivot d_j = a_jj - sum_k l_jk^2 is not above
/// relTol * |a_jj| (NaN included): the test is relative to the row's own diagonal, so it
/// is blind to symmetric diagonal scaling, as Cholesky's accuracy is.
template <typename T, int N>
class Llt {
 public:
  /// Default relative pivot tolerance: N machine epsilons.
  static constexpr T kDefaultRelTol = T(N) * Epsilon<T>::value;

  /// Factors the lower triangle of a.
  GTO_HD explicit Llt(const Matrix<T, N, N>& a, T relTol = kDefaultRelTol)
      : l_(Matrix<T, N, N>::zero()), status_(FactorStatus::kOk) {
    GTO_FACTOR_UNROLL
    for (int j = 0; j < N; ++j) {
      T d = a(j, j);
      GTO_FACTOR_UNROLL
      for (int k = 0; k < j; ++k) d -= l_(j, k) * l_(j, k);
      const bool good = d > relTol * gto::abs(a(j, j));
      if (!good) status_ = FactorStatus::kNotPositiveDefinite;
      // On failure a zero column keeps every later value finite; status_ says not to use it.
      const T ljj = good ? gto::sqrt(d) : T(0);
      const T inv = good ? T(1) / ljj : T(0);
      l_(j, j) = ljj;
      invDiag_[j] = inv;
      GTO_FACTOR_UNROLL
      for (int i = j + 1; i < N; ++i) {
        T s = a(i, j);
        GTO_FACTOR_UNROLL
        for (int k = 0; k < j; ++k) s -= l_(i, k) * l_(j, k);
        l_(i, j) = s * inv;
      }
    }
  }

  /// kOk, or kNotPositiveDefinite.
  GTO_HD_INLINE FactorStatus status() const { return status_; }
  /// True when status() is kOk.
  GTO_HD_INLINE bool ok() const { return status_ == FactorStatus::kOk; }
  /// The lower triangular factor L (zeros above the diagonal).
  GTO_HD_INLINE const Matrix<T, N, N>& matrixL() const { return l_; }

  /// Solves A X = B for X (B: N x C, each column a right-hand side).
  template <int C>
  GTO_HD Matrix<T, N, C> solve(const Matrix<T, N, C>& b) const {
    Matrix<T, N, C> x = b;
    detail::forwardSubstitute(l_, invDiag_, x);
    detail::backSubstituteTransposed(l_, invDiag_, x);
    return x;
  }

 private:
  Matrix<T, N, N> l_;  ///< L, zeros above the diagonal.
  T invDiag_[N];       ///< 1 / l_jj, or 0 after a failed pivot.
  FactorStatus status_;
};

/// Factorization A = L D L^T of a symmetric N x N matrix without pivoting (L unit lower
/// triangular, D diagonal). Reads only the lower triangle of A.
/// Without pivoting it exists for SPD matrices and for symmetric quasi-definite ones
/// ([H B^T; B -C] with H, C positive definite: the KKT matrices of a regularized Newton
/// step), in any symmetric ordering. negativePivots() is the inertia's negative count.
/// Fails with kSingular when |d_j| <= relTol * (|a_jj| + sum_k l_jk^2 |d_k|), the scale of
/// the terms that d_j is the difference of, or when d_j is NaN.
template <typename T, int N>
class Ldlt {
 public:
  /// Default relative pivot tolerance: N machine epsilons.
  static constexpr T kDefaultRelTol = T(N) * Epsilon<T>::value;

  /// Factors the lower triangle of a.
  GTO_HD explicit Ldlt(const Matrix<T, N, N>& a, T relTol = kDefaultRelTol)
      : l_(Matrix<T, N, N>::identity()), negativePivots_(0), status_(FactorStatus::kOk) {
    GTO_FACTOR_UNROLL
    for (int j = 0; j < N; ++j) {
      // w_k = l_jk d_k, shared by d_j and by every l_ij of this column.
      T w[N];
      T d = a(j, j);
      T scale = gto::abs(a(j, j));
      GTO_FACTOR_UNROLL
      for (int k = 0; k < j; ++k) {
        w[k] = l_(j, k) * d_[k];
        d -= l_(j, k) * w[k];
        scale += l_(j, k) * l_(j, k) * gto::abs(d_[k]);
      }
      const bool good = gto::abs(d) > relTol * scale;
      if (!good) status_ = FactorStatus::kSingular;
      // On failure d_j = 0 with a zero reciprocal keeps later values finite.
      d_[j] = good ? d : T(0);
      invD_[j] = good ? T(1) / d : T(0);
      negativePivots_ += (good && d < T(0)) ? 1 : 0;
      GTO_FACTOR_UNROLL
      for (int i = j + 1; i < N; ++i) {
        T s = a(i, j);
        GTO_FACTOR_UNROLL
        for (int k = 0; k < j; ++k) s -= l_(i, k) * w[k];
        l_(i, j) = s * invD_[j];
      }
    }
  }

  /// kOk, or kSingular.
  GTO_HD_INLINE FactorStatus status() const { return status_; }
  /// True when status() is kOk.
  GTO_HD_INLINE bool ok() const { return status_ == FactorStatus::kOk; }
  /// The unit lower triangular factor L.
  GTO_HD_INLINE const Matrix<T, N, N>& matrixL() const { return l_; }
  /// The diagonal of D.
  GTO_HD_INLINE Vector<T, N> vectorD() const {
    Vector<T, N> d;
    GTO_FACTOR_UNROLL
    for (int k = 0; k < N; ++k) d[k] = d_[k];
    return d;
  }
  /// Number of negative pivots d_j (Sylvester: the number of negative eigenvalues of A).
  GTO_HD_INLINE int negativePivots() const { return negativePivots_; }

  /// Solves A X = B for X (B: N x C, each column a right-hand side).
  template <int C>
  GTO_HD Matrix<T, N, C> solve(const Matrix<T, N, C>& b) const {
    Matrix<T, N, C> x = b;
    detail::forwardSubstitute(l_, static_cast<const T*>(nullptr), x);
    GTO_FACTOR_UNROLL
    for (int i = 0; i < N; ++i) {
      GTO_FACTOR_UNROLL
      for (int j = 0; j < C; ++j) x(i, j) *= invD_[i];
    }
    detail::backSubstituteTransposed(l_, static_cast<const T*>(nullptr), x);
    return x;
  }

 private:
  Matrix<T, N, N> l_;   ///< Unit lower triangular L (zeros above the diagonal).
  T d_[N];              ///< Diagonal of D (0 after a failed pivot).
  T invD_[N];           ///< 1 / d_j (0 after a failed pivot).
  int negativePivots_;  ///< Count of d_j < 0.
  FactorStatus status_;
};

}  // namespace gto
