/// @file
/// ExprBase: the CRTP base of Matrix and of every expression node, and the evaluation
/// protocol they share.
///
/// Protocol: every node type E derives from ExprBase<E, T, R, C> and provides
///   template <int i, int j> GTO_HD_INLINE T coeff() const;
/// which returns entry (i, j) with i, j known at compile time, so that an expression tree
/// collapses into straight-line code with no runtime indexing. Writable nodes (Matrix and
/// blocks of a non-const Matrix) also provide me<i, j>() returning T&.
///
/// Ownership: nodes hold leaf Matrices by const reference and sub-expressions by value. An
/// expression must therefore not outlive the matrices it reads: `auto e = a + b * c;` is
/// fine while a, b, c live, but `auto e = f() + a;` dangles after the statement ends, since
/// f()'s temporary is gone. Assign expressions to a Matrix (or call .eval()) to keep them.
///
/// Aliasing: assigning an expression to a Matrix or block evaluates it into a temporary
/// first, so `A = A * A` and `A = A.transpose()` are correct. `dst.noalias() = expr` writes
/// straight into dst (no temporary; saves registers for big products in kernels) and is
/// correct only when expr does not read dst.
#pragma once

#include <type_traits>
#include <utility>

#include "gto/config.h"

/// Inlining of whole-expression evaluation loops: forced under nvcc, so that in kernels
/// everything stays in registers; left to the compiler's judgement by host compilers, for
/// which forcing big unrolled bodies into one function only makes builds slow.
#if defined(__CUDACC__)
#define GTO_EVAL_INLINE GTO_HD_INLINE
#else
#define GTO_EVAL_INLINE inline
#endif

namespace gto {

template <typename T, int R, int C>
class Matrix;
template <typename Op, typename E>
class CwiseUnary;
template <typename Op, typename L, typename Rt>
class CwiseBinary;
template <typename L, typename Rt>
class Product;
template <typename E>
class Transpose;
template <typename Xpr, int r0, int c0, int BR, int BC>
class Block;

namespace detail {

/// How a node stores an operand of expression type E: leaf matrices by const reference,
/// everything else (nodes, block views) by value.
template <typename E>
struct Nested {
  using type = E;
};
template <typename T, int R, int C>
struct Nested<Matrix<T, R, C>> {
  using type = const Matrix<T, R, C>&;
};
/// Stored type of an operand of expression type E.
template <typename E>
using NestedT = typename Nested<E>::type;

/// True for expressions whose coefficients cost no arithmetic (matrices and views of them);
/// products read their operands' coefficients many times and evaluate the others first.
template <typename E>
struct IsCheap : std::false_type {};
template <typename T, int R, int C>
struct IsCheap<Matrix<T, R, C>> : std::true_type {};

/// True for expressions that can be assigned to (Matrix, blocks of a non-const Matrix).
template <typename E>
struct IsWritable : std::false_type {};
template <typename T, int R, int C>
struct IsWritable<Matrix<T, R, C>> : std::true_type {};

/// Compile-time check that two operands have the same scalar type and shape.
template <typename T, int R, int C, typename T2, int R2, int C2>
GTO_HD_INLINE constexpr void checkSameShape() {
  static_assert(std::is_same<T, T2>::value,
                "gto: operands have different scalar types (no implicit float/double mixing; "
                "convert one with .cast<T>())");
  static_assert(R == R2 && C == C2, "gto: operands must have the same shape (rows and columns)");
}

/// Compile-time check that a vector operation gets vectors of N entries.
template <int R, int C, int N>
GTO_HD_INLINE constexpr void checkVectorSize() {
  static_assert(R == 1 || C == 1, "gto: this operation needs a vector (one row or one column)");
  static_assert(R * C == N, "gto: vector operands have the wrong number of entries");
}

/// Linear coefficient k of a vector expression (row or column).
template <int k, typename E>
GTO_HD_INLINE typename E::Scalar vcoeff(const E& e) {
  if constexpr (E::kCols == 1) {
    return e.template coeff<k, 0>();
  } else {
    return e.template coeff<0, k>();
  }
}

template <int C, typename Dst, typename Src, int... k>
GTO_EVAL_INLINE void assignCoeffs(Dst& dst, const Src& src, std::integer_sequence<int, k...>) {
  ((dst.template me<k / C, k % C>() = src.template coeff<k / C, k % C>()), ...);
}
/// dst(i, j) = src(i, j) for every entry, written directly (no temporary; src must not read dst).
template <typename Dst, typename Src>
GTO_EVAL_INLINE void assignDirect(Dst& dst, const Src& src) {
  assignCoeffs<Src::kCols>(dst, src, std::make_integer_sequence<int, Src::kSize>{});
}

/// Origin and shape of the sub-vector segment<s, n> of an R x C vector.
template <int R, int C, int s, int n>
struct Segment {
  static_assert(R == 1 || C == 1, "gto: segment/head/tail need a vector (one row or one column)");
  static_assert(s >= 0 && n > 0 && s + n <= R * C, "gto: segment<s, n> exceeds the vector");
  static constexpr int r0 = C == 1 ? s : 0;
  static constexpr int c0 = C == 1 ? 0 : s;
  static constexpr int rows = C == 1 ? n : 1;
  static constexpr int cols = C == 1 ? 1 : n;
};

}  // namespace detail

/// CRTP base of all matrix expressions of scalar T and shape R x C. Holds no data.
/// Members are the Eigen spellings of unary operations; binary operations are free
/// functions (see gto/linalg.h for the full list).
template <typename Derived, typename T, int R, int C>
class ExprBase {
 public:
  /// Scalar type of the entries.
  using Scalar = T;
  /// Number of rows.
  static constexpr int kRows = R;
  /// Number of columns.
  static constexpr int kCols = C;
  /// Number of entries.
  static constexpr int kSize = R * C;

  /// The expression as its concrete node type.
  GTO_HD_INLINE const Derived& derived() const { return static_cast<const Derived&>(*this); }

  /// Entry (i, j) of the expression, computed (bounds checked at compile time).
  template <int i, int j>
  GTO_HD_INLINE T me() const {
    static_assert(i >= 0 && i < R && j >= 0 && j < C, "gto: me<i, j> index out of range");
    return derived().template coeff<i, j>();
  }
  /// Entry i of a vector expression, computed (bounds checked at compile time).
  template <int i>
  GTO_HD_INLINE T ve() const {
    static_assert(R == 1 || C == 1, "gto: ve<i> needs a vector");
    static_assert(i >= 0 && i < R * C, "gto: ve<i> index out of range");
    return detail::vcoeff<i>(derived());
  }

  /// The expression evaluated into a Matrix.
  GTO_HD_INLINE Matrix<T, R, C> eval() const { return Matrix<T, R, C>(derived()); }

  /// Transpose (a view; no copy).
  GTO_HD_INLINE Transpose<Derived> transpose() const { return Transpose<Derived>(derived()); }

  /// Read-only block of BR x BC entries starting at (r0, c0).
  template <int r0, int c0, int BR, int BC>
  GTO_HD_INLINE Block<detail::NestedT<Derived>, r0, c0, BR, BC> block() const {
    return Block<detail::NestedT<Derived>, r0, c0, BR, BC>(derived());
  }
  /// Read-only row i.
  template <int i>
  GTO_HD_INLINE Block<detail::NestedT<Derived>, i, 0, 1, C> row() const {
    return block<i, 0, 1, C>();
  }
  /// Read-only column j.
  template <int j>
  GTO_HD_INLINE Block<detail::NestedT<Derived>, 0, j, R, 1> col() const {
    return block<0, j, R, 1>();
  }
  /// Read-only n entries of a vector starting at entry s.
  template <int s, int n, typename S = detail::Segment<R, C, s, n>>
  GTO_HD_INLINE Block<detail::NestedT<Derived>, S::r0, S::c0, S::rows, S::cols> segment() const {
    return block<S::r0, S::c0, S::rows, S::cols>();
  }
  /// Read-only first n entries of a vector.
  template <int n, typename S = detail::Segment<R, C, 0, n>>
  GTO_HD_INLINE Block<detail::NestedT<Derived>, S::r0, S::c0, S::rows, S::cols> head() const {
    return block<S::r0, S::c0, S::rows, S::cols>();
  }
  /// Read-only last n entries of a vector.
  template <int n, typename S = detail::Segment<R, C, R * C - n, n>>
  GTO_HD_INLINE Block<detail::NestedT<Derived>, S::r0, S::c0, S::rows, S::cols> tail() const {
    return block<S::r0, S::c0, S::rows, S::cols>();
  }

  // Defined in cwise.h.
  /// Element-wise product with other (same shape).
  template <typename O, typename T2, int R2, int C2>
  GTO_HD_INLINE auto cwiseProduct(const ExprBase<O, T2, R2, C2>& other) const;
  /// Each entry converted to scalar type U.
  template <typename U>
  GTO_HD_INLINE auto cast() const;

  // Defined in reductions.h.
  /// Dot product with another vector of as many entries.
  template <typename O, typename T2, int R2, int C2>
  GTO_HD_INLINE T dot(const ExprBase<O, T2, R2, C2>& other) const;
  /// Cross product with another 3-vector (evaluated).
  template <typename O, typename T2, int R2, int C2>
  GTO_HD_INLINE Matrix<T, R, C> cross(const ExprBase<O, T2, R2, C2>& other) const;
  /// Sum of squares of all entries (squared Frobenius norm for matrices).
  GTO_HD_INLINE T squaredNorm() const;
  /// Euclidean norm (Frobenius norm for matrices).
  GTO_HD_INLINE T norm() const;
  /// The expression divided by its norm (evaluated); returned unchanged if its norm is 0.
  GTO_HD_INLINE Matrix<T, R, C> normalized() const;
  /// Sum of the diagonal entries (0..min(R, C)-1).
  GTO_HD_INLINE T trace() const;
  /// Sum of all entries.
  GTO_HD_INLINE T sum() const;
  /// Largest absolute value of any entry.
  GTO_HD_INLINE T maxAbs() const;

 protected:
  ExprBase() = default;
};

/// Assignment target that writes expression results straight into dst, with no temporary.
/// Made by dst.noalias(); correct only if the right-hand side does not read dst.
template <typename Dst>
class NoAlias {
 public:
  /// The destination type (Matrix or Block).
  using D = std::remove_reference_t<Dst>;

  /// Wraps the destination (a Matrix& or a block view by value).
  GTO_HD_INLINE explicit NoAlias(Dst dst) : dst_(dst) {}
  /// dst = e, written directly.
  template <typename E, typename T2, int R2, int C2>
  GTO_HD_INLINE D& operator=(const ExprBase<E, T2, R2, C2>& e) {
    detail::checkSameShape<typename D::Scalar, D::kRows, D::kCols, T2, R2, C2>();
    detail::assignDirect(dst_, e.derived());
    return dst_;
  }
  /// dst += e, written directly (defined in cwise.h).
  template <typename E, typename T2, int R2, int C2>
  GTO_HD_INLINE D& operator+=(const ExprBase<E, T2, R2, C2>& e);
  /// dst -= e, written directly (defined in cwise.h).
  template <typename E, typename T2, int R2, int C2>
  GTO_HD_INLINE D& operator-=(const ExprBase<E, T2, R2, C2>& e);

 private:
  Dst dst_;
};

}  // namespace gto
