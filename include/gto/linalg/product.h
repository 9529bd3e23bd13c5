/// @file
/// Product: matrix-matrix and matrix-vector products, coefficients summed over k at compile
/// time (one product, then fused multiply-adds, detail::fusedSum).
#pragma once

#include <type_traits>
#include <utility>

#include "gto/config.h"
#include "gto/linalg/expression.h"
#include "gto/linalg/matrix.h"
#include "gto/linalg/scalar_math.h"

namespace gto {

namespace detail {

/// How a product stores an operand: views of matrices as usual; any other expression is
/// evaluated into a Matrix first, since a product reads each operand entry many times.
template <typename E>
using ProductNestedT =
    std::conditional_t<IsCheap<E>::value, NestedT<E>,
                       Matrix<typename E::Scalar, E::kRows, E::kCols>>;

/// sum over k < K of a_k b_k for a Terms type with a<k>() and b<k>(): a_0 b_0, then each
/// further term fused in, left to right: fmadd(a_k, b_k, s). One multiply and K - 1 fused
/// multiply-adds, the fewest instructions a sum of K products can take. Why not pairs (two
/// products fused into one add each): pairs shorten one sum's dependency chain, but they cost
/// K / 2 more instructions, and the kernel's sums come in groups (a product's entries, the
/// rows of a block) that hide each other's latency: on an H100 the pairs' kernel ran 2.6%
/// longer at N = 32 in float (docs/benchmarks.md, nineteenth session). Host and device run
/// this same order, so both round alike.
template <typename T, int K, typename Terms, int... m>
GTO_HD_INLINE T fusedSum(const Terms& t, std::integer_sequence<int, m...>) {
  static_assert(K >= 1, "gto: a sum of products needs at least one term");
  T s = t.template a<0>() * t.template b<0>();
  ((s = gto::fmadd(t.template a<m + 1>(), t.template b<m + 1>(), s)), ...);
  return s;
}
/// The sequence fusedSum<T, K> takes: the K - 1 terms after the first.
template <int K>
using FusedSumSequence = std::make_integer_sequence<int, K - 1>;

/// Terms of entry (i, j) of l * r: l(i, k) and r(k, j).
template <int i, int j, typename L, typename Rt>
struct ProductTerms {
  const L& l;   ///< left operand
  const Rt& r;  ///< right operand
  /// l(i, k).
  template <int k>
  GTO_HD_INLINE typename L::Scalar a() const { return l.template coeff<i, k>(); }
  /// r(k, j).
  template <int k>
  GTO_HD_INLINE typename L::Scalar b() const { return r.template coeff<k, j>(); }
};

/// Entry (i, j) of l * r, summed as fusedSum does.
template <int i, int j, typename L, typename Rt>
GTO_HD_INLINE typename L::Scalar productCoeff(const L& l, const Rt& r) {
  return fusedSum<typename L::Scalar, L::kCols>(ProductTerms<i, j, L, Rt>{l, r},
                                                FusedSumSequence<L::kCols>{});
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
    return detail::productCoeff<i, j>(l_, r_);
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
