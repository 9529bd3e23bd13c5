/// @file
/// Product: matrix-matrix and matrix-vector products, coefficients summed over k at compile
/// time (k = 0, 1, ... in order, so each entry is one chain of fused multiply-adds).
#pragma once

#include <type_traits>
#include <utility>

#include "gto/config.h"
#include "gto/linalg/expression.h"
#include "gto/linalg/matrix.h"

namespace gto {

namespace detail {

/// How a product stores an operand: views of matrices as usual; any other expression is
/// evaluated into a Matrix first, since a product reads each operand entry many times.
template <typename E>
using ProductNestedT =
    std::conditional_t<IsCheap<E>::value, NestedT<E>,
                       Matrix<typename E::Scalar, E::kRows, E::kCols>>;

template <int i, int j, typename L, typename Rt, int... k>
GTO_HD_INLINE typename L::Scalar productCoeff(const L& l, const Rt& r,
                                              std::integer_sequence<int, k...>) {
  return (... + (l.template coeff<i, k>() * r.template coeff<k, j>()));
}

}  // namespace detail

/// Matrix product l * r of an R x K and a K x C expression (K checked at compile time).
template <typename L, typename Rt>
class Product : public ExprBase<Product<L, Rt>, typename L::Scalar, L::kRows, Rt::kCols> {
  static_assert(std::is_same<typename L::Scalar, typename Rt::Scalar>::value,
                "gto: operands have different scalar types (no implicit float/double mixing; "
                "convert one with .cast<T>())");
  static_assert(L::kCols == Rt::kRows,
                "gto: matrix product needs lhs columns == rhs rows (inner dimensions differ)");

 public:
  /// The product of l and r (non-leaf operands other than views are evaluated here).
  GTO_HD_INLINE Product(const L& l, const Rt& r) : l_(l), r_(r) {}
  /// Expression protocol: entry (i, j) = sum over k of l(i, k) * r(k, j).
  template <int i, int j>
  GTO_HD_INLINE typename L::Scalar coeff() const {
    return detail::productCoeff<i, j>(l_, r_, std::make_integer_sequence<int, L::kCols>{});
  }

 private:
  detail::ProductNestedT<L> l_;
  detail::ProductNestedT<Rt> r_;
};

/// Matrix product a * b (a's columns must equal b's rows).
template <typename A, typename T, int R, int K, typename B, typename T2, int K2, int C>
GTO_HD_INLINE Product<A, B> operator*(const ExprBase<A, T, R, K>& a,
                                      const ExprBase<B, T2, K2, C>& b) {
  return Product<A, B>(a.derived(), b.derived());
}

/// dst = dst * e (e square, same size as dst's columns), through a temporary.
template <typename D, typename E, typename T, int N,
          typename = std::enable_if_t<detail::IsWritable<std::decay_t<D>>::value>>
GTO_HD_INLINE D&& operator*=(D&& dst, const ExprBase<E, T, N, N>& e) {
  dst = dst * e;
  return static_cast<D&&>(dst);
}

}  // namespace gto
