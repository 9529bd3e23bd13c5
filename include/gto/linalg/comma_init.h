/// @file
/// Comma initializer: `m << 1, 2, 3, 4;` fills a Matrix or writable block in row-major order.
/// Over-fill (more values than entries) does not compile; under-fill (fewer values) is caught
/// when the statement ends: on the host it prints a message and aborts, on the device it
/// traps. `(Matrix<float, 2, 2>() << 1, 2, 3, 4).finished()` yields the filled matrix.
#pragma once

#include <cassert>
#include <type_traits>
#if !defined(__CUDA_ARCH__)
#include <cstdio>
#include <cstdlib>
#endif

#include "gto/config.h"
#include "gto/linalg/expression.h"
#include "gto/linalg/matrix.h"

namespace gto {

namespace detail {
/// Reports a comma initializer that got `given` of `size` values, and stops.
GTO_HD_INLINE void commaUnderFill(int given, int size) {
#if defined(__CUDA_ARCH__)
  (void)given;
  (void)size;
  assert(!"gto comma initializer: too few coefficients (under-fill)");
  __trap();
#else
  std::fprintf(stderr, "gto comma initializer: too few coefficients (under-fill): %d of %d\n",
               given, size);
  std::abort();
#endif
}
}  // namespace detail

/// State of `dst << v0, v1, ...` after k values; the position is part of the type, so a
/// value past the end is a compile error.
template <typename Dst, int k>
class CommaInit {
 public:
  /// The destination type (Matrix or Block).
  using D = std::remove_reference_t<Dst>;
  /// Scalar type of the entries.
  using Scalar = typename D::Scalar;

  /// Continues filling dst at entry k (dst already holds entries 0..k-1).
  GTO_HD_INLINE explicit CommaInit(Dst dst) : dst_(dst) {}
  CommaInit(const CommaInit&) = delete;
  CommaInit& operator=(const CommaInit&) = delete;

  /// Writes the next entry (row-major order).
  GTO_HD_INLINE CommaInit<Dst, k + 1> operator,(Scalar v) {
    static_assert(k < D::kSize, "gto comma initializer: too many coefficients (over-fill)");
    if constexpr (k < D::kSize) dst_.template me<k / D::kCols, k % D::kCols>() = v;
    consumed_ = true;
    return CommaInit<Dst, k + 1>(dst_);
  }
  /// The filled destination; every entry must have been given.
  GTO_HD_INLINE D& finished() {
    if (k != D::kSize) detail::commaUnderFill(k, D::kSize);
    consumed_ = true;
    return dst_;
  }
  /// Checks, at the end of the statement, that every entry was given.
  GTO_HD_INLINE ~CommaInit() {
    if (!consumed_ && k != D::kSize) detail::commaUnderFill(k, D::kSize);
  }

 private:
  Dst dst_;
  bool consumed_ = false;
};

namespace detail {
/// How a comma initializer holds its destination: a Matrix by reference, a block view by value.
template <typename D>
struct CommaStored {
  using type = D;
};
template <typename T, int R, int C>
struct CommaStored<Matrix<T, R, C>> {
  using type = Matrix<T, R, C>&;
};
}  // namespace detail

/// Starts a comma initializer on a Matrix or writable block: `m << v0, v1, ...`.
template <typename D,
          typename = std::enable_if_t<detail::IsWritable<std::decay_t<D>>::value &&
                                      !std::is_const<std::remove_reference_t<D>>::value>>
GTO_HD_INLINE CommaInit<typename detail::CommaStored<std::decay_t<D>>::type, 1> operator<<(
    D&& dst, typename std::decay_t<D>::Scalar v) {
  dst.template me<0, 0>() = v;
  return CommaInit<typename detail::CommaStored<std::decay_t<D>>::type, 1>(dst);
}

}  // namespace gto
