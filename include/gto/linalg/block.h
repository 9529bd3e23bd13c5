/// @file
/// Block: a BR x BC window at compile-time offset (r0, c0) into a matrix or expression;
/// writable when it looks into a non-const Matrix (or a writable block).
#pragma once

#include <type_traits>

#include "gto/config.h"
#include "gto/linalg/expression.h"
#include "gto/linalg/matrix.h"

namespace gto {

/// BR x BC block of Xpr starting at (r0, c0). Xpr is the stored type: Matrix& (writable),
/// const Matrix& (read-only) or an expression or block held by value. Made by
/// m.block<r0, c0, BR, BC>(), m.row<i>(), m.col<j>(), v.segment<s, n>(), v.head<n>(),
/// v.tail<n>(). Assigning to a block goes through a temporary, so overlapping blocks of the
/// same matrix may be assigned to each other; block.noalias() skips the temporary.
template <typename Xpr, int r0, int c0, int BR, int BC>
class Block : public ExprBase<Block<Xpr, r0, c0, BR, BC>,
                              typename std::remove_reference_t<Xpr>::Scalar, BR, BC> {
  using X = std::remove_const_t<std::remove_reference_t<Xpr>>;
  static_assert(BR > 0 && BC > 0, "gto: block<r0, c0, R, C> needs positive R and C");
  static_assert(r0 >= 0 && c0 >= 0 && r0 + BR <= X::kRows && c0 + BC <= X::kCols,
                "gto: block<r0, c0, R, C> exceeds the matrix it is taken from");

 public:
  /// Scalar type of the entries.
  using Scalar = typename X::Scalar;

  /// View into x.
  GTO_HD_INLINE explicit Block(Xpr x) : x_(x) {}
  /// Copies the view (not the entries).
  Block(const Block&) = default;

  /// Expression protocol: entry (i, j).
  template <int i, int j>
  GTO_HD_INLINE Scalar coeff() const {
    return x_.template coeff<r0 + i, c0 + j>();
  }
  /// Entry (i, j): a reference when writable, a value otherwise.
  template <int i, int j>
  GTO_HD_INLINE decltype(auto) me() const {
    static_assert(i >= 0 && i < BR && j >= 0 && j < BC, "gto: me<i, j> index out of range");
    return x_.template me<r0 + i, c0 + j>();
  }
  /// Entry i of a vector block: a reference when writable, a value otherwise.
  template <int i>
  GTO_HD_INLINE decltype(auto) ve() const {
    static_assert(BR == 1 || BC == 1, "gto: ve<i> needs a vector");
    static_assert(i >= 0 && i < BR * BC, "gto: ve<i> index out of range");
    return me<(BC == 1 ? i : 0), (BC == 1 ? 0 : i)>();
  }

  /// Writes e into the block through a temporary (e may read the same matrix).
  template <typename E, typename T2, int R2, int C2>
  GTO_HD_INLINE Block& operator=(const ExprBase<E, T2, R2, C2>& e) {
    static_assert(detail::IsWritable<Block>::value,
                  "gto: cannot assign to a block of a const matrix or of an expression");
    detail::checkSameShape<Scalar, BR, BC, T2, R2, C2>();
    const Matrix<Scalar, BR, BC> tmp(e);
    detail::assignDirect(*this, tmp);
    return *this;
  }
  /// Writes the entries of another block of the same type (through a temporary).
  GTO_HD_INLINE Block& operator=(const Block& other) {
    return *this = static_cast<const ExprBase<Block, Scalar, BR, BC>&>(other);
  }
  /// Target for assignments that skip the aliasing temporary (see expression.h).
  GTO_HD_INLINE NoAlias<Block> noalias() const {
    static_assert(detail::IsWritable<Block>::value,
                  "gto: cannot assign to a block of a const matrix or of an expression");
    return NoAlias<Block>(*this);
  }

 private:
  Xpr x_;
};

namespace detail {
template <typename Xpr, int r0, int c0, int BR, int BC>
struct IsCheap<Block<Xpr, r0, c0, BR, BC>>
    : IsCheap<std::remove_const_t<std::remove_reference_t<Xpr>>> {};
template <typename T, int R, int C, int r0, int c0, int BR, int BC>
struct IsWritable<Block<Matrix<T, R, C>&, r0, c0, BR, BC>> : std::true_type {};
template <typename B, int r0, int c0, int BR, int BC>
struct IsWritable<Block<B, r0, c0, BR, BC>> : IsWritable<B> {};
}  // namespace detail

}  // namespace gto
