/// @file
/// Matrix<T, R, C>: a fixed-size, row-major matrix in a plain array, usable on host and device.
#pragma once

#include <cassert>

#include "gto/config.h"

namespace gto {

/// Fixed-size dense matrix with R rows and C columns stored row-major in a plain array.
/// Vectors are Matrix<T, N, 1>. Storage is trivially copyable, so it can live in shared
/// memory, be memcpy'd to the device, and stay in registers when indexed with constants.
template <typename T, int R, int C>
class Matrix {
  static_assert(R > 0 && C > 0, "gto::Matrix dimensions must be positive");

 public:
  /// Scalar type of the entries.
  using Scalar = T;
  /// Number of rows.
  static constexpr int kRows = R;
  /// Number of columns.
  static constexpr int kCols = C;
  /// Number of entries.
  static constexpr int kSize = R * C;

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

  /// All-zero matrix.
  GTO_HD_INLINE static Matrix zero() { return constant(T(0)); }
  /// Matrix with every entry equal to v.
  GTO_HD_INLINE static Matrix constant(T v) {
    Matrix m;
    GTO_UNROLL
    for (int k = 0; k < R * C; ++k) m.data_[k] = v;
    return m;
  }
  /// Identity (ones on the main diagonal, also for non-square shapes).
  GTO_HD_INLINE static Matrix identity() {
    Matrix m;
    GTO_UNROLL
    for (int i = 0; i < R; ++i) {
      GTO_UNROLL
      for (int j = 0; j < C; ++j) m.data_[i * C + j] = (i == j) ? T(1) : T(0);
    }
    return m;
  }

  /// Row-major storage; public so that Matrix stays an aggregate-friendly standard-layout type.
  T data_[R * C];
};

/// Column vector of N entries.
template <typename T, int N>
using Vector = Matrix<T, N, 1>;

}  // namespace gto
