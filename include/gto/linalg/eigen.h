/// @file
/// Host-only conversions between gto::Matrix and Eigen's fixed-size matrices.
#pragma once

#if defined(__CUDA_ARCH__)
#error "gto/linalg/eigen.h is host-only"
#endif

#include <Eigen/Core>

#include "gto/linalg/expression.h"
#include "gto/linalg/matrix.h"

namespace gto {

/// The Eigen fixed-size matrix type with the shape of an R x C gto expression.
template <typename T, int R, int C>
using EigenMatrix = Eigen::Matrix<T, R, C>;

/// Copies a gto matrix or expression into an Eigen fixed-size matrix (host only).
template <typename E, typename T, int R, int C>
inline EigenMatrix<T, R, C> toEigen(const ExprBase<E, T, R, C>& e) {
  const Matrix<T, R, C> m(e);
  EigenMatrix<T, R, C> out;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) out(i, j) = m(i, j);
  return out;
}

/// Copies a fixed-size Eigen matrix or expression into a gto::Matrix (host only).
template <typename Derived>
inline Matrix<typename Derived::Scalar, Derived::RowsAtCompileTime, Derived::ColsAtCompileTime>
fromEigen(const Eigen::MatrixBase<Derived>& e) {
  constexpr int R = Derived::RowsAtCompileTime;
  constexpr int C = Derived::ColsAtCompileTime;
  static_assert(R != Eigen::Dynamic && C != Eigen::Dynamic,
                "gto::fromEigen needs a fixed-size Eigen matrix");
  Matrix<typename Derived::Scalar, R, C> out;
  for (int i = 0; i < R; ++i)
    for (int j = 0; j < C; ++j) out(i, j) = e(i, j);
  return out;
}

}  // namespace gto
