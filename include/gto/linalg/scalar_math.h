/// @file
/// Scalar math for host and device: gto::sqrt, gto::abs, ... resolve to the CUDA device
/// functions under __CUDA_ARCH__ and to std:: on the host, for float and double.
#pragma once

#include <cmath>
#include <type_traits>

#include "gto/config.h"
#include "gto/linalg/sincos.h"

namespace gto {

/// The arithmetic type a scalar type computes in: T itself for float and double; a wrapper
/// such as Counted<T> (linalg/counted.h) specializes it, so precision-dependent choices
/// (kIsSingle) follow the wrapped type.
template <typename T>
struct ScalarBase {
  using type = T;  ///< the scalar itself
};
/// Whether scalar type T computes in single precision.
template <typename T>
constexpr bool kIsSingle = std::is_same<typename ScalarBase<T>::type, float>::value;

// The functions are templates restricted to float and double, so that a plain ::sqrt(double)
// always wins overload resolution over them: `using namespace gto;` then leaves calls in
// other code (CUDA's own headers included) unambiguous. Call them qualified: gto::sqrt(x).
#if defined(__CUDA_ARCH__)
#define GTO_SCALAR_MATH_(name, fname, dname)                                         \
  /** name(x) for float and double, on host and device. */                          \
  template <typename T>                                                             \
  GTO_HD_INLINE std::enable_if_t<std::is_floating_point<T>::value, T> name(T x) {   \
    if constexpr (std::is_same<T, float>::value) {                                  \
      return ::fname(x);                                                            \
    } else {                                                                        \
      return ::dname(x);                                                            \
    }                                                                               \
  }
#define GTO_SCALAR_MATH2_(name, fname, dname)                                        \
  /** name(y, x) for float and double, on host and device. */                       \
  template <typename T>                                                             \
  GTO_HD_INLINE std::enable_if_t<std::is_floating_point<T>::value, T> name(T y, T x) { \
    if constexpr (std::is_same<T, float>::value) {                                  \
      return ::fname(y, x);                                                         \
    } else {                                                                        \
      return ::dname(y, x);                                                         \
    }                                                                               \
  }
#else
#define GTO_SCALAR_MATH_(name, fname, dname)                                         \
  /** name(x) for float and double, on host and device. */                          \
  template <typename T>                                                             \
  GTO_HD_INLINE std::enable_if_t<std::is_floating_point<T>::value, T> name(T x) {   \
    return std::name(x);                                                            \
  }
#define GTO_SCALAR_MATH2_(name, fname, dname)                                        \
  /** name(y, x) for float and double, on host and device. */                       \
  template <typename T>                                                             \
  GTO_HD_INLINE std::enable_if_t<std::is_floating_point<T>::value, T> name(T y, T x) { \
    return std::name(y, x);                                                         \
  }
#endif

GTO_SCALAR_MATH_(sqrt, sqrtf, sqrt)
GTO_SCALAR_MATH_(abs, fabsf, fabs)
GTO_SCALAR_MATH_(floor, floorf, floor)
#if defined(__CUDA_ARCH__)
// CUDA's sin/cos keep a Payne-Hanek scratch array in local memory (a stack frame as soon as a
// kernel calls two of them); ours stay in registers. Same contract as gto::sincos.
/** sin(x) for float and double, on the device without local memory. */
template <typename T>
GTO_HD_INLINE std::enable_if_t<std::is_floating_point<T>::value, T> sin(T x) {
  return sinRegs(x);
}
/** cos(x) for float and double, on the device without local memory. */
template <typename T>
GTO_HD_INLINE std::enable_if_t<std::is_floating_point<T>::value, T> cos(T x) {
  return cosRegs(x);
}
/** tan(x) for float and double, on the device without local memory (as sin/cos). */
template <typename T>
GTO_HD_INLINE std::enable_if_t<std::is_floating_point<T>::value, T> tan(T x) {
  T s, c;
  sincos(x, &s, &c);
  return s / c;
}
#else
GTO_SCALAR_MATH_(sin, sinf, sin)
GTO_SCALAR_MATH_(cos, cosf, cos)
GTO_SCALAR_MATH_(tan, tanf, tan)
#endif
GTO_SCALAR_MATH_(asin, asinf, asin)
GTO_SCALAR_MATH_(acos, acosf, acos)
GTO_SCALAR_MATH_(atan, atanf, atan)
GTO_SCALAR_MATH_(exp, expf, exp)
GTO_SCALAR_MATH_(log, logf, log)
GTO_SCALAR_MATH2_(atan2, atan2f, atan2)
#undef GTO_SCALAR_MATH_
#undef GTO_SCALAR_MATH2_

/// a * b + c rounded once (IEEE fused multiply-add), the same bits on host and device. The
/// solver's products and eliminations use it so that the kernel, which is built without
/// nvcc's FMA contraction (cuda/CMakeLists.txt), still gets FFMA where it matters: explicit
/// fma is exact on both sides, so the CPU backends and the kernel take the same branches.
/// On the host it is one instruction where the build has -mfma (GTO_HOST_FMA), else libm's.
template <typename T>
GTO_HD_INLINE std::enable_if_t<std::is_floating_point<T>::value, T> fmadd(T a, T b, T c) {
#if defined(__CUDA_ARCH__)
  if constexpr (std::is_same<T, float>::value) {
    return ::fmaf(a, b, c);
  } else {
    return ::fma(a, b, c);
  }
#else
  return std::fma(a, b, c);
#endif
}

/// The larger of a and b, as `a < b ? b : a` (so a when they compare equal or b is NaN).
template <typename T>
GTO_HD_INLINE T max(T a, T b) {
  return a < b ? b : a;
}
/// The smaller of a and b, as `b < a ? b : a`.
template <typename T>
GTO_HD_INLINE T min(T a, T b) {
  return b < a ? b : a;
}

}  // namespace gto
