/// @file
/// Transpose: a read-only view of an expression with rows and columns swapped.
#pragma once

#include "gto/config.h"
#include "gto/linalg/expression.h"

namespace gto {

/// Transpose of e: entry (i, j) is e(j, i). A view; costs nothing until read.
template <typename E>
class Transpose : public ExprBase<Transpose<E>, typename E::Scalar, E::kCols, E::kRows> {
 public:
  /// View of e transposed.
  GTO_HD_INLINE explicit Transpose(const E& e) : e_(e) {}
  /// Expression protocol: entry (i, j).
  template <int i, int j>
  GTO_HD_INLINE typename E::Scalar coeff() const {
    return e_.template coeff<j, i>();
  }

 private:
  detail::NestedT<E> e_;
};

namespace detail {
template <typename E>
struct IsCheap<Transpose<E>> : IsCheap<E> {};
}  // namespace detail

/// Transpose of a (same as a.transpose()).
template <typename A, typename T, int R, int C>
GTO_HD_INLINE Transpose<A> transpose(const ExprBase<A, T, R, C>& a) {
  return a.transpose();
}

}  // namespace gto
