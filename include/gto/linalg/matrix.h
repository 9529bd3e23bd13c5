/// @file
/// Matrix<T, R, C>: a fixed-size, row-major matrix in a plain array, usable on host and device.
#pragma once

#include <cassert>
#include <type_traits>
#include <utility>

#include "gto/config.h"
#include "gto/linalg/expression.h"

namespace gto {

/// Fixed-size dense matrix with R rows and C columns stored row-major in a plain array.
/// Vectors are Matrix<T, N, 1>. Storage is trivially copyable and standard-layout (the CRTP
/// base holds no data), so it can live in shared memory, be memcpy'd to the device, and stay
/// in registers when indexed with constants. Default construction leaves entries
/// uninitialized, as for a plain array; use zero(), identity(), constant() or `m << ...`.
template <typename T, int R, int C>
class Matrix : public ExprBase<Matrix<T, R, C>, T, R, C> {
  static_assert(R > 0 && C > 0, "gto::Matrix dimensions must be positive");
  using Base = ExprBase<Matrix<T, R, C>, T, R, C>;

 public:
  /// Scalar type of the entries.
  using Scalar = T;
  /// Number of rows.
  static constexpr int kRows = R;
  /// Number of columns.
  static constexpr int kCols = C;
  /// Number of entries.
  static constexpr int kSize = R * C;

  /// Uninitialized entries (trivial, so Matrix can be a __shared__ variable).
  Matrix() = default;
  /// Entries in row-major order, e.g. Vector<float, 3> v(x, y, z); needs exactly R*C values
  /// (arithmetic, or T itself where T is a class such as Counted<float>).
  template <typename... S,
            typename = std::enable_if_t<(sizeof...(S) == R * C) && (sizeof...(S) > 1) &&
                                        ((std::is_arithmetic<S>::value || std::is_same<S, T>::value) && ...)>>
  GTO_HD_INLINE Matrix(S... values) : data_{static_cast<T>(values)...} {}
  /// A 1x1 matrix holding v.
  template <typename S, typename = std::enable_if_t<(R * C == 1) &&
                                                    (std::is_arithmetic<S>::value || std::is_same<S, T>::value)>>
  GTO_HD_INLINE explicit Matrix(S v) : data_{static_cast<T>(v)} {}
  /// Evaluates an expression of the same scalar type and shape.
  template <typename E, typename T2, int R2, int C2>
  GTO_HD_INLINE Matrix(const ExprBase<E, T2, R2, C2>& e) {  // NOLINT: implicit like Eigen
    detail::checkSameShape<T, R, C, T2, R2, C2>();
    detail::assignDirect(*this, e.derived());
  }
  /// Assigns an expression through a temporary, so that the expression may read *this
  /// (A = A * A is correct). Use noalias() to skip the temporary.
  template <typename E, typename T2, int R2, int C2>
  GTO_HD_INLINE Matrix& operator=(const ExprBase<E, T2, R2, C2>& e) {
    detail::checkSameShape<T, R, C, T2, R2, C2>();
    const Matrix tmp(e);
    return *this = tmp;
  }

  /// Loads R*C entries in row-major order from src.
  GTO_HD_INLINE static Matrix load(const T* src) { return loadSeq(src, Indices()); }
  /// Stores the R*C entries in row-major order to dst.
  GTO_HD_INLINE void store(T* dst) const { storeSeq(dst, Indices()); }

  /// Compile-time element access: row i, column j (bounds checked at compile time).
  template <int i, int j>
  GTO_HD_INLINE T& me() {
    static_assert(i >= 0 && i < R && j >= 0 && j < C, "gto::Matrix::me index out of range");
    return data_[i * C + j];
  }
  /// Compile-time element access: row i, column j (bounds checked at compile time).
  template <int i, int j>
  GTO_HD_INLINE const T& me() const {
    static_assert(i >= 0 && i < R && j >= 0 && j < C, "gto::Matrix::me index out of range");
    return data_[i * C + j];
  }
  /// Compile-time vector element access (row or column vectors only).
  template <int i>
  GTO_HD_INLINE T& ve() {
    static_assert(R == 1 || C == 1, "gto::Matrix::ve needs a vector");
    static_assert(i >= 0 && i < R * C, "gto::Matrix::ve index out of range");
    return data_[i];
  }
  /// Compile-time vector element access (row or column vectors only).
  template <int i>
  GTO_HD_INLINE const T& ve() const {
    static_assert(R == 1 || C == 1, "gto::Matrix::ve needs a vector");
    static_assert(i >= 0 && i < R * C, "gto::Matrix::ve index out of range");
    return data_[i];
  }
  /// Expression protocol: entry (i, j) (see expression.h).
  template <int i, int j>
  GTO_HD_INLINE const T& coeff() const {
    return data_[i * C + j];
  }

  /// Runtime element access (host convenience; in kernels use it only in unrolled loops).
  GTO_HD_INLINE T& operator()(int i, int j) {
    assert(i >= 0 && i < R && j >= 0 && j < C);
    return data_[i * C + j];
  }
  /// Runtime element access (host convenience; in kernels use it only in unrolled loops).
  GTO_HD_INLINE const T& operator()(int i, int j) const {
    assert(i >= 0 && i < R && j >= 0 && j < C);
    return data_[i * C + j];
  }
  /// Runtime linear access in storage (row-major) order.
  GTO_HD_INLINE T& operator[](int k) {
    assert(k >= 0 && k < R * C);
    return data_[k];
  }
  /// Runtime linear access in storage (row-major) order.
  GTO_HD_INLINE const T& operator[](int k) const {
    assert(k >= 0 && k < R * C);
    return data_[k];
  }

  /// Pointer to the row-major storage.
  GTO_HD_INLINE T* data() { return data_; }
  /// Pointer to the row-major storage.
  GTO_HD_INLINE const T* data() const { return data_; }

  using Base::block;
  using Base::col;
  using Base::head;
  using Base::row;
  using Base::segment;
  using Base::tail;
  /// Writable block of BR x BC entries starting at (r0, c0) (defined in block.h).
  template <int r0, int c0, int BR, int BC>
  GTO_HD_INLINE Block<Matrix&, r0, c0, BR, BC> block() {
    return Block<Matrix&, r0, c0, BR, BC>(*this);
  }
  /// Writable row i.
  template <int i>
  GTO_HD_INLINE Block<Matrix&, i, 0, 1, C> row() {
    return block<i, 0, 1, C>();
  }
  /// Writable column j.
  template <int j>
  GTO_HD_INLINE Block<Matrix&, 0, j, R, 1> col() {
    return block<0, j, R, 1>();
  }
  /// Writable n entries of a vector starting at entry s.
  template <int s, int n, typename S = detail::Segment<R, C, s, n>>
  GTO_HD_INLINE Block<Matrix&, S::r0, S::c0, S::rows, S::cols> segment() {
    return block<S::r0, S::c0, S::rows, S::cols>();
  }
  /// Writable first n entries of a vector.
  template <int n, typename S = detail::Segment<R, C, 0, n>>
  GTO_HD_INLINE Block<Matrix&, S::r0, S::c0, S::rows, S::cols> head() {
    return block<S::r0, S::c0, S::rows, S::cols>();
  }
  /// Writable last n entries of a vector.
  template <int n, typename S = detail::Segment<R, C, R * C - n, n>>
  GTO_HD_INLINE Block<Matrix&, S::r0, S::c0, S::rows, S::cols> tail() {
    return block<S::r0, S::c0, S::rows, S::cols>();
  }

  /// Target for assignments that skip the aliasing temporary (see expression.h).
  GTO_HD_INLINE NoAlias<Matrix&> noalias() { return NoAlias<Matrix&>(*this); }

  /// All-zero matrix.
  GTO_HD_INLINE static Matrix zero() { return constant(T(0)); }
  /// Matrix with every entry equal to v.
  GTO_HD_INLINE static Matrix constant(T v) { return constantSeq(v, Indices()); }
  /// Identity (ones on the main diagonal, also for non-square shapes).
  GTO_HD_INLINE static Matrix identity() { return identitySeq(Indices()); }

  /// Row-major storage; public so that Matrix stays a plain standard-layout type.
  T data_[R * C];

 private:
  // Whole-matrix loops are pack expansions over the entries, so every index is a constant.
  using Indices = std::make_integer_sequence<int, R * C>;
  template <int... k>
  GTO_HD_INLINE static Matrix loadSeq(const T* src, std::integer_sequence<int, k...>) {
    return Matrix(src[k]...);
  }
  template <int... k>
  GTO_HD_INLINE void storeSeq(T* dst, std::integer_sequence<int, k...>) const {
    ((dst[k] = data_[k]), ...);
  }
  template <int... k>
  GTO_HD_INLINE static Matrix constantSeq(T v, std::integer_sequence<int, k...>) {
    return Matrix(((void)k, v)...);
  }
  template <int... k>
  GTO_HD_INLINE static Matrix identitySeq(std::integer_sequence<int, k...>) {
    return Matrix((k / C == k % C ? T(1) : T(0))...);
  }
};

/// Column vector of N entries.
template <typename T, int N>
using Vector = Matrix<T, N, 1>;

}  // namespace gto
