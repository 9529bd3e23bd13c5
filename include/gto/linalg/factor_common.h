/// @file
/// What the fixed-size factorizations (Lu, Llt, Ldlt) share: the status they end with, the
/// machine epsilon their default pivot tolerances are measured in, their unroll macro and
/// their triangular substitutions.
#pragma once

#include "gto/config.h"
#include "gto/linalg/matrix.h"
#include "gto/linalg/scalar_math.h"

/// Unroll for the factorizations' O(N^3) loops: full in device code (constant indices keep
/// the factors in registers), left to the compiler on the host, where forcing it costs
/// minutes of g++ time per 16x16 instantiation and buys nothing (a CPU indexes memory).
#if defined(__CUDA_ARCH__)
#define GTO_FACTOR_UNROLL GTO_UNROLL
#else
#define GTO_FACTOR_UNROLL
#endif

namespace gto {

/// Outcome of a factorization; anything but kOk means solves and inverses are meaningless
/// (they stay finite where the input was, but must not be used).
enum class FactorStatus : int {
  kOk = 0,                   ///< Every pivot passed the relative test; results are usable.
  kSingular = 1,             ///< A pivot was zero, NaN or tiny relative to its scale (LU, LDLT).
  kNotPositiveDefinite = 2,  ///< A Cholesky pivot was not positive relative to its scale (LLT).
};

/// Machine epsilon of T (float or double); a plain constant, so device code needs no
/// --expt-relaxed-constexpr for std::numeric_limits.
template <typename T>
struct Epsilon;
/// Machine epsilon of float: 2^-23.
template <>
struct Epsilon<float> {
  /// The value.
  static constexpr float value = 1.1920928955078125e-07f;
};
/// Machine epsilon of double: 2^-52.
template <>
struct Epsilon<double> {
  /// The value.
  static constexpr double value = 2.220446049250313080847263336181640625e-16;
};

namespace detail {

// The substitutions sum each entry's known terms as a fused dot product (l_i0 x_0, then
// fmadd left to right, as detail::fusedSum) and subtract it once. Why not x_i -= l_ik x_k fused
// in place: that put the FMA's latency on every step of the entry's chain, where the multiplies
// had run ahead, and the CPU solver ran 1.29x longer (AMD EPYC, serial, N = 32 float,
// eighteenth session). The dot form keeps the CPU's time (1.00x) and made the kernel 3.3%
// faster at N = 32 in float on an H100 (docs/benchmarks.md, nineteenth session).

/// Solves L Y = B in place (L lower triangular; unit diagonal when invDiag is null).
template <typename T, int N, int C>
GTO_HD_INLINE void forwardSubstitute(const Matrix<T, N, N>& l, const T* invDiag, Matrix<T, N, C>& x) {
  GTO_FACTOR_UNROLL
  for (int i = 0; i < N; ++i) {
    GTO_FACTOR_UNROLL
    for (int j = 0; j < C; ++j) {
      if (i > 0) {
        T s = l(i, 0) * x(0, j);
        GTO_FACTOR_UNROLL
        for (int k = 1; k < i; ++k) s = gto::fmadd(l(i, k), x(k, j), s);
        x(i, j) -= s;
      }
    }
    if (invDiag != nullptr) {
      GTO_FACTOR_UNROLL
      for (int j = 0; j < C; ++j) x(i, j) *= invDiag[i];
    }
  }
}

/// Solves L^T Y = B in place (L lower triangular; unit diagonal when invDiag is null).
template <typename T, int N, int C>
GTO_HD_INLINE void backSubstituteTransposed(const Matrix<T, N, N>& l, const T* invDiag,
                                            Matrix<T, N, C>& x) {
  GTO_FACTOR_UNROLL
  for (int i = N - 1; i >= 0; --i) {
    GTO_FACTOR_UNROLL
    for (int j = 0; j < C; ++j) {
      if (i + 1 < N) {
        T s = l(i + 1, i) * x(i + 1, j);
        GTO_FACTOR_UNROLL
        for (int k = i + 2; k < N; ++k) s = gto::fmadd(l(k, i), x(k, j), s);
        x(i, j) -= s;
      }
    }
    if (invDiag != nullptr) {
      GTO_FACTOR_UNROLL
      for (int j = 0; j < C; ++j) x(i, j) *= invDiag[i];
    }
  }
}

/// Solves U Y = B in place (U upper triangular, its diagonal's reciprocals in invDiag;
/// invDiag null: u's own diagonal holds the reciprocals, as a compact Lu stores them).
template <typename T, int N, int C>
GTO_HD_INLINE void backSubstitute(const Matrix<T, N, N>& u, const T* invDiag, Matrix<T, N, C>& x) {
  GTO_FACTOR_UNROLL
  for (int i = N - 1; i >= 0; --i) {
    GTO_FACTOR_UNROLL
    for (int j = 0; j < C; ++j) {
      if (i + 1 < N) {
        T s = u(i, i + 1) * x(i + 1, j);
        GTO_FACTOR_UNROLL
        for (int k = i + 2; k < N; ++k) s = gto::fmadd(u(i, k), x(k, j), s);
        x(i, j) -= s;
      }
    }
    const T inv = invDiag != nullptr ? invDiag[i] : u(i, i);
    GTO_FACTOR_UNROLL
    for (int j = 0; j < C; ++j) x(i, j) *= inv;
  }
}

}  // namespace detail

}  // namespace gto
