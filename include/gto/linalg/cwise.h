/// @file
/// Coefficient-wise expression nodes: sum, difference, negation, element-wise product,
/// product with and division by a scalar, scalar type conversion; and the compound
/// assignments +=, -=, *= scalar, /= scalar.
#pragma once

#include <type_traits>

#include "gto/config.h"
#include "gto/linalg/expression.h"
#include "gto/linalg/matrix.h"

namespace gto {

namespace detail {

/// a + b.
struct SumOp {
  template <typename T>
  GTO_HD_INLINE T operator()(T a, T b) const {
    return a + b;
  }
};
/// a - b.
struct DifferenceOp {
  template <typename T>
  GTO_HD_INLINE T operator()(T a, T b) const {
    return a - b;
  }
};
/// a * b, element-wise.
struct CwiseProductOp {
  template <typename T>
  GTO_HD_INLINE T operator()(T a, T b) const {
    return a * b;
  }
};
/// -a.
struct NegateOp {
  template <typename T>
  GTO_HD_INLINE T operator()(T a) const {
    return -a;
  }
};
/// a * s for a scalar s held by the node.
template <typename T>
struct ScalarProductOp {
  T s;
  GTO_HD_INLINE T operator()(T a) const { return a * s; }
};
/// a / s for a scalar s held by the node (a true division, as Eigen does).
template <typename T>
struct ScalarQuotientOp {
  T s;
  GTO_HD_INLINE T operator()(T a) const { return a / s; }
};
/// static_cast<U>(a).
template <typename U>
struct CastOp {
  template <typename T>
  GTO_HD_INLINE U operator()(T a) const {
    return static_cast<U>(a);
  }
};

/// The scalar type of E, in a non-deduced context (so `2 * a` converts 2 to a's scalar).
template <typename E>
using ScalarOf = typename E::Scalar;

}  // namespace detail

/// Coefficient-wise unary operation op(e(i, j)); op may carry state (a scalar).
template <typename Op, typename E>
class CwiseUnary
    : public ExprBase<CwiseUnary<Op, E>,
                      decltype(std::declval<Op>()(std::declval<typename E::Scalar>())), E::kRows,
                      E::kCols> {
 public:
  /// Wraps e with the operation op.
  GTO_HD_INLINE CwiseUnary(const E& e, Op op) : e_(e), op_(op) {}
  /// Expression protocol: entry (i, j).
  template <int i, int j>
  GTO_HD_INLINE auto coeff() const {
    return op_(e_.template coeff<i, j>());
  }

 private:
  detail::NestedT<E> e_;
  Op op_;
};

/// Coefficient-wise binary operation op(l(i, j), r(i, j)) of two same-shaped expressions.
template <typename Op, typename L, typename Rt>
class CwiseBinary : public ExprBase<CwiseBinary<Op, L, Rt>, typename L::Scalar, L::kRows, L::kCols> {
 public:
  /// Combines l and r (same scalar type and shape, checked at compile time).
  GTO_HD_INLINE CwiseBinary(const L& l, const Rt& r) : l_(l), r_(r) {
    detail::checkSameShape<typename L::Scalar, L::kRows, L::kCols, typename Rt::Scalar,
                           Rt::kRows, Rt::kCols>();
  }
  /// Expression protocol: entry (i, j).
  template <int i, int j>
  GTO_HD_INLINE typename L::Scalar coeff() const {
    return Op()(l_.template coeff<i, j>(), r_.template coeff<i, j>());
  }

 private:
  detail::NestedT<L> l_;
  detail::NestedT<Rt> r_;
};

/// a + b (same shape).
template <typename A, typename T, int R, int C, typename B, typename T2, int R2, int C2>
GTO_HD_INLINE CwiseBinary<detail::SumOp, A, B> operator+(const ExprBase<A, T, R, C>& a,
                                                         const ExprBase<B, T2, R2, C2>& b) {
  detail::checkSameShape<T, R, C, T2, R2, C2>();
  return CwiseBinary<detail::SumOp, A, B>(a.derived(), b.derived());
}
/// a - b (same shape).
template <typename A, typename T, int R, int C, typename B, typename T2, int R2, int C2>
GTO_HD_INLINE CwiseBinary<detail::DifferenceOp, A, B> operator-(const ExprBase<A, T, R, C>& a,
                                                                const ExprBase<B, T2, R2, C2>& b) {
  detail::checkSameShape<T, R, C, T2, R2, C2>();
  return CwiseBinary<detail::DifferenceOp, A, B>(a.derived(), b.derived());
}
/// -a.
template <typename A, typename T, int R, int C>
GTO_HD_INLINE CwiseUnary<detail::NegateOp, A> operator-(const ExprBase<A, T, R, C>& a) {
  return CwiseUnary<detail::NegateOp, A>(a.derived(), detail::NegateOp());
}
/// a * s for a scalar s.
template <typename A, typename T, int R, int C>
GTO_HD_INLINE CwiseUnary<detail::ScalarProductOp<T>, A> operator*(const ExprBase<A, T, R, C>& a,
                                                                  detail::ScalarOf<A> s) {
  return CwiseUnary<detail::ScalarProductOp<T>, A>(a.derived(), detail::ScalarProductOp<T>{s});
}
/// s * a for a scalar s (computed as a * s, which is the same in IEEE arithmetic).
template <typename A, typename T, int R, int C>
GTO_HD_INLINE CwiseUnary<detail::ScalarProductOp<T>, A> operator*(detail::ScalarOf<A> s,
                                                                  const ExprBase<A, T, R, C>& a) {
  return a * s;
}
/// a / s for a scalar s (a division per entry, not a multiplication by 1/s).
template <typename A, typename T, int R, int C>
GTO_HD_INLINE CwiseUnary<detail::ScalarQuotientOp<T>, A> operator/(const ExprBase<A, T, R, C>& a,
                                                                   detail::ScalarOf<A> s) {
  return CwiseUnary<detail::ScalarQuotientOp<T>, A>(a.derived(), detail::ScalarQuotientOp<T>{s});
}
/// Element-wise product of a and b (same shape).
template <typename A, typename T, int R, int C, typename B, typename T2, int R2, int C2>
GTO_HD_INLINE CwiseBinary<detail::CwiseProductOp, A, B> cwiseProduct(
    const ExprBase<A, T, R, C>& a, const ExprBase<B, T2, R2, C2>& b) {
  detail::checkSameShape<T, R, C, T2, R2, C2>();
  return CwiseBinary<detail::CwiseProductOp, A, B>(a.derived(), b.derived());
}

template <typename Derived, typename T, int R, int C>
template <typename O, typename T2, int R2, int C2>
GTO_HD_INLINE auto ExprBase<Derived, T, R, C>::cwiseProduct(
    const ExprBase<O, T2, R2, C2>& other) const {
  return gto::cwiseProduct(*this, other);
}

template <typename Derived, typename T, int R, int C>
template <typename U>
GTO_HD_INLINE auto ExprBase<Derived, T, R, C>::cast() const {
  return CwiseUnary<detail::CastOp<U>, Derived>(derived(), detail::CastOp<U>());
}

/// dst += e through a temporary (e may read dst); dst is a Matrix or a writable block.
template <typename D, typename E, typename T, int R, int C,
          typename = std::enable_if_t<detail::IsWritable<std::decay_t<D>>::value>>
GTO_HD_INLINE D&& operator+=(D&& dst, const ExprBase<E, T, R, C>& e) {
  dst = dst + e;
  return static_cast<D&&>(dst);
}
/// dst -= e through a temporary (e may read dst); dst is a Matrix or a writable block.
template <typename D, typename E, typename T, int R, int C,
          typename = std::enable_if_t<detail::IsWritable<std::decay_t<D>>::value>>
GTO_HD_INLINE D&& operator-=(D&& dst, const ExprBase<E, T, R, C>& e) {
  dst = dst - e;
  return static_cast<D&&>(dst);
}
/// dst *= s for a scalar s; dst is a Matrix or a writable block.
template <typename D, typename = std::enable_if_t<detail::IsWritable<std::decay_t<D>>::value>>
GTO_HD_INLINE D&& operator*=(D&& dst, detail::ScalarOf<std::decay_t<D>> s) {
  detail::assignDirect(dst, dst * s);
  return static_cast<D&&>(dst);
}
/// dst /= s for a scalar s; dst is a Matrix or a writable block.
template <typename D, typename = std::enable_if_t<detail::IsWritable<std::decay_t<D>>::value>>
GTO_HD_INLINE D&& operator/=(D&& dst, detail::ScalarOf<std::decay_t<D>> s) {
  detail::assignDirect(dst, dst / s);
  return static_cast<D&&>(dst);
}

template <typename Dst>
template <typename E, typename T2, int R2, int C2>
GTO_HD_INLINE typename NoAlias<Dst>::D& NoAlias<Dst>::operator+=(const ExprBase<E, T2, R2, C2>& e) {
  detail::checkSameShape<typename D::Scalar, D::kRows, D::kCols, T2, R2, C2>();
  detail::assignDirect(dst_, dst_ + e);
  return dst_;
}
template <typename Dst>
template <typename E, typename T2, int R2, int C2>
GTO_HD_INLINE typename NoAlias<Dst>::D& NoAlias<Dst>::operator-=(const ExprBase<E, T2, R2, C2>& e) {
  detail::checkSameShape<typename D::Scalar, D::kRows, D::kCols, T2, R2, C2>();
  detail::assignDirect(dst_, dst_ - e);
  return dst_;
}

}  // namespace gto
