/// @file
/// Reductions and small helpers: dot, cross, outer, skew, and the members squaredNorm, norm,
/// normalized, trace, sum, maxAbs. Sums run left to right over entries in row-major order
/// (dot and squaredNorm: one product, then fused multiply-adds, detail::fusedSum).
#pragma once

#include <utility>

#include "gto/config.h"
#include "gto/linalg/cwise.h"
#include "gto/linalg/expression.h"
#include "gto/linalg/matrix.h"
#include "gto/linalg/product.h"
#include "gto/linalg/scalar_math.h"
#include "gto/linalg/transpose.h"

namespace gto {

namespace detail {

/// Terms of a dot product: entries k of a and b (vectors, row or column).
template <typename A, typename B>
struct DotTerms {
  const A& x;  ///< first vector
  const B& y;  ///< second vector
  /// x_k.
  template <int k>
  GTO_HD_INLINE typename A::Scalar a() const { return vcoeff<k>(x); }
  /// y_k.
  template <int k>
  GTO_HD_INLINE typename A::Scalar b() const { return vcoeff<k>(y); }
};
/// Terms of a squared norm: entry k of e (row-major) twice.
template <typename E>
struct SquareTerms {
  const E& e;  ///< the expression
  /// e_k.
  template <int k>
  GTO_HD_INLINE typename E::Scalar a() const {
    return e.template coeff<k / E::kCols, k % E::kCols>();
  }
  /// e_k again.
  template <int k>
  GTO_HD_INLINE typename E::Scalar b() const { return a<k>(); }
};
template <typename E, int... k>
GTO_HD_INLINE typename E::Scalar sumCoeffs(const E& e, std::integer_sequence<int, k...>) {
  return (... + e.template coeff<k / E::kCols, k % E::kCols>());
}
template <typename E, int... k>
GTO_HD_INLINE typename E::Scalar traceCoeffs(const E& e, std::integer_sequence<int, k...>) {
  return (... + e.template coeff<k, k>());
}
template <typename E, int... k>
GTO_HD_INLINE typename E::Scalar maxAbsCoeffs(const E& e, std::integer_sequence<int, k...>) {
  typename E::Scalar m = gto::abs(e.template coeff<0, 0>());
  ((m = gto::max(m, gto::abs(e.template coeff<k / E::kCols, k % E::kCols>()))), ...);
  return m;
}

}  // namespace detail

/// Dot product of two vectors with as many entries (row or column).
template <typename A, typename T, int R, int C, typename B, typename T2, int R2, int C2>
GTO_HD_INLINE T dot(const ExprBase<A, T, R, C>& a, const ExprBase<B, T2, R2, C2>& b) {
  detail::checkSameShape<T, R * C, 1, T2, R2 * C2, 1>();
  detail::checkVectorSize<R, C, R * C>();
  detail::checkVectorSize<R2, C2, R * C>();
  return detail::fusedSum<T, R * C>(detail::DotTerms<A, B>{a.derived(), b.derived()},
                                     detail::FusedSumSequence<R * C>{});
}

/// Cross product a x b of two 3-vectors, evaluated; same shape as a.
template <typename A, typename T, int R, int C, typename B, typename T2, int R2, int C2>
GTO_HD_INLINE Matrix<T, R, C> cross(const ExprBase<A, T, R, C>& a,
                                    const ExprBase<B, T2, R2, C2>& b) {
  detail::checkSameShape<T, R * C, 1, T2, R2 * C2, 1>();
  detail::checkVectorSize<R, C, 3>();
  detail::checkVectorSize<R2, C2, 3>();
  const Matrix<T, R, C> u(a);
  const Matrix<T, R2, C2> v(b);
  return Matrix<T, R, C>(u.template ve<1>() * v.template ve<2>() - u.template ve<2>() * v.template ve<1>(),
                         u.template ve<2>() * v.template ve<0>() - u.template ve<0>() * v.template ve<2>(),
                         u.template ve<0>() * v.template ve<1>() - u.template ve<1>() * v.template ve<0>());
}

/// Outer product a * b^T of two column vectors (a lazy N x M product).
template <typename A, typename T, int N, typename B, typename T2, int M>
GTO_HD_INLINE Product<A, Transpose<B>> outer(const ExprBase<A, T, N, 1>& a,
                                             const ExprBase<B, T2, M, 1>& b) {
  return Product<A, Transpose<B>>(a.derived(), b.transpose());
}

/// Skew-symmetric cross-product matrix of a 3-vector: skew(v) * w == cross(v, w).
template <typename A, typename T, int R, int C>
GTO_HD_INLINE Matrix<T, 3, 3> skew(const ExprBase<A, T, R, C>& v) {
  detail::checkVectorSize<R, C, 3>();
  const Matrix<T, R, C> u(v);
  const T x = u.template ve<0>(), y = u.template ve<1>(), z = u.template ve<2>();
  return Matrix<T, 3, 3>(T(0), -z, y,  //
                         z, T(0), -x,  //
                         -y, x, T(0));
}

template <typename Derived, typename T, int R, int C>
template <typename O, typename T2, int R2, int C2>
GTO_HD_INLINE T ExprBase<Derived, T, R, C>::dot(const ExprBase<O, T2, R2, C2>& other) const {
  return gto::dot(*this, other);
}
template <typename Derived, typename T, int R, int C>
template <typename O, typename T2, int R2, int C2>
GTO_HD_INLINE Matrix<T, R, C> ExprBase<Derived, T, R, C>::cross(
    const ExprBase<O, T2, R2, C2>& other) const {
  return gto::cross(*this, other);
}
template <typename Derived, typename T, int R, int C>
GTO_HD_INLINE T ExprBase<Derived, T, R, C>::squaredNorm() const {
  return detail::fusedSum<T, R * C>(detail::SquareTerms<Derived>{derived()},
                                     detail::FusedSumSequence<R * C>{});
}
template <typename Derived, typename T, int R, int C>
GTO_HD_INLINE T ExprBase<Derived, T, R, C>::norm() const {
  return gto::sqrt(squaredNorm());
}
template <typename Derived, typename T, int R, int C>
GTO_HD_INLINE Matrix<T, R, C> ExprBase<Derived, T, R, C>::normalized() const {
  const Matrix<T, R, C> m(derived());
  const T n2 = m.squaredNorm();
  if (!(n2 > T(0))) return m;
  return m / gto::sqrt(n2);
}
template <typename Derived, typename T, int R, int C>
GTO_HD_INLINE T ExprBase<Derived, T, R, C>::trace() const {
  return detail::traceCoeffs(derived(), std::make_integer_sequence<int, (R < C ? R : C)>{});
}
template <typename Derived, typename T, int R, int C>
GTO_HD_INLINE T ExprBase<Derived, T, R, C>::sum() const {
  return detail::sumCoeffs(derived(), std::make_integer_sequence<int, R * C>{});
}
template <typename Derived, typename T, int R, int C>
GTO_HD_INLINE T ExprBase<Derived, T, R, C>::maxAbs() const {
  return detail::maxAbsCoeffs(derived(), std::make_integer_sequence<int, R * C>{});
}

}  // namespace gto
