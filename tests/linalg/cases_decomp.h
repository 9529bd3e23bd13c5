// Test cases for the factorizations (LU, LLT, LDLT) and rotations of gto/linalg, following
// tests/linalg/case.h: run() is GTO_HD and uses only gto/linalg, so the CUDA harness runs
// DecompCases in a kernel and compares with the host. makeInput gives inputs the operation
// is well conditioned on: diagonally dominant for LU, SPD for LLT, SPD and quasi-definite
// for LDLT, rotation vectors at generic, tiny (1e-7) and near-pi angles. The Eigen-checked
// host tests (decomp_*_test.cpp) draw their matrices from the same generators.
#pragma once

#include <cmath>
#include <random>

#include "gto/linalg/cholesky.h"
#include "gto/linalg/lu.h"
#include "gto/linalg/rotation.h"
#include "linalg/case.h"
#include "linalg/cases_core.h"

namespace gto::test {

// ---- Input generators (host only; row-major N x N into a) ---------------------------------

/// Random matrix, entries in [-1, 1], then made strictly diagonally dominant by rows:
/// |a_ii| = sum_j!=i |a_ij| + 1, with a random sign (cond_inf below ~2N+1).
template <typename T>
void fillDiagonallyDominant(std::mt19937& rng, T* a, int n) {
  fillUniform(rng, a, n * n);
  for (int i = 0; i < n; ++i) {
    double rowSum = 0.0;
    for (int j = 0; j < n; ++j)
      if (j != i) rowSum += std::abs(static_cast<double>(a[i * n + j]));
    a[i * n + i] = static_cast<T>((a[i * n + i] < 0 ? -1.0 : 1.0) * (rowSum + 1.0));
  }
}

/// Random symmetric positive definite M M^T / n + I (eigenvalues in [1, ~n + 1]).
template <typename T>
void fillSpd(std::mt19937& rng, T* a, int n) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double m[16 * 16];
  for (int k = 0; k < n * n; ++k) m[k] = u(rng);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      double s = 0.0;
      for (int k = 0; k < n; ++k) s += m[i * n + k] * m[j * n + k];
      a[i * n + j] = static_cast<T>(s / n + (i == j ? 1.0 : 0.0));
    }
}

/// Random symmetric quasi-definite [H B^T; B -C] (H: k x k and C SPD, B in [-1, 1]): the
/// shape of a regularized KKT matrix; inertia (k, n - k, 0).
template <typename T>
void fillQuasiDefinite(std::mt19937& rng, T* a, int n, int k) {
  T h[16 * 16], c[16 * 16], b[16 * 16];
  fillSpd(rng, h, k);
  fillSpd(rng, c, n - k);
  fillUniform(rng, b, (n - k) * k);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      T v;
      if (i < k && j < k) v = h[i * k + j];
      else if (i >= k && j >= k) v = -c[(i - k) * (n - k) + (j - k)];
      else if (i >= k) v = b[(i - k) * k + j];
      else v = b[(j - k) * k + i];
      a[i * n + j] = v;
    }
}

/// Rotation vector angle * axis, axis uniform on the sphere (never a zero vector).
template <typename T>
void fillRotationVector(std::mt19937& rng, T* r, double angle) {
  std::normal_distribution<double> g;
  double v[3], n2 = 0.0;
  do {
    n2 = 0.0;
    for (double& x : v) {
      x = g(rng);
      n2 += x * x;
    }
  } while (n2 < 1e-6);
  for (int k = 0; k < 3; ++k) r[k] = static_cast<T>(angle * v[k] / std::sqrt(n2));
}

/// Three rotation vectors: a generic angle in [0.1, 3], a tiny one (1e-7 times [1, 2]) and
/// one within 1e-4 of pi (where w ~ 5e-5 is still far above rounding, so host and device
/// agree on its sign).
template <typename T>
void fillRotationTriple(std::mt19937& rng, T* r) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double pi = 3.14159265358979323846;
  fillRotationVector(rng, r, 0.1 + 2.9 * u(rng));
  fillRotationVector(rng, r + 3, 1e-7 * (1.0 + u(rng)));
  fillRotationVector(rng, r + 6, pi - 1e-4 * (0.5 + u(rng)));
}

namespace decomp {

inline constexpr char kLu[] = "lu";
inline constexpr char kLlt[] = "llt";
inline constexpr char kLdlt[] = "ldlt";
inline constexpr char kLdltQuasi[] = "ldltQuasiDefinite";

/// Does a case holding `live` N x N matrices of T at once need more than the ~200 registers
/// a thread can give data (255 minus addresses and loop state)? Then its kernel may spill.
template <typename T, int N>
constexpr bool exceedsRegisters(int live) {
  return live * N * N * int(sizeof(T) / 4) > 200;
}

/// LU of a diagonally dominant A: x = A^-1 b, A^-1, det A, ok.
template <int N>
struct LuCase {
  static constexpr const char* kName = core::CaseName<kLu, N>::kBuffer.s;
  static constexpr int kIn = N * N + N, kOut = N + N * N + 2;
  /// The factors and the inverse being formed are both live: 2 N^2 values.
  template <typename T>
  static constexpr bool kMaySpill = exceedsRegisters<T, N>(2);
  template <typename T>
  static void makeInput(std::mt19937& rng, T* in) {
    fillDiagonallyDominant(rng, in, N);
    fillSigned(rng, in + N * N, N);
  }
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    const Lu<T, N> lu(core::get<T, N, N>(in));
    out = core::put(lu.solve(core::get<T, N, 1>(in + N * N)), out);
    out = core::put(lu.inverse(), out);
    out = core::put(lu.determinant(), out);
    core::put(lu.ok() ? T(1) : T(0), out);
  }
};

/// LLT of an SPD A: L, x = A^-1 b, ok.
template <int N>
struct LltCase {
  static constexpr const char* kName = core::CaseName<kLlt, N>::kBuffer.s;
  static constexpr int kIn = N * N + N, kOut = N * N + N + 1;
  /// A and L are both live while L is formed.
  template <typename T>
  static constexpr bool kMaySpill = exceedsRegisters<T, N>(2);
  template <typename T>
  static void makeInput(std::mt19937& rng, T* in) {
    fillSpd(rng, in, N);
    fillSigned(rng, in + N * N, N);
  }
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    const Llt<T, N> llt(core::get<T, N, N>(in));
    out = core::put(llt.matrixL(), out);
    out = core::put(llt.solve(core::get<T, N, 1>(in + N * N)), out);
    core::put(llt.ok() ? T(1) : T(0), out);
  }
};

/// LDLT of an SPD matrix, or of a quasi-definite one with K = (N + 1) / 2 positive pivots:
/// L, D, x = A^-1 b, the number of negative pivots, ok. (A bool, not the name, is the
/// template parameter: nvcc's kernel stubs cannot spell a const char* template argument.)
template <int N, bool kQuasiDefinite>
struct LdltCaseOf {
  static constexpr int K = kQuasiDefinite ? (N + 1) / 2 : N;
  static constexpr const char* kName =
      kQuasiDefinite ? core::CaseName<kLdltQuasi, N>::kBuffer.s : core::CaseName<kLdlt, N>::kBuffer.s;
  static constexpr int kIn = N * N + N, kOut = N * N + 2 * N + 2;
  /// A and L are both live while L is formed.
  template <typename T>
  static constexpr bool kMaySpill = exceedsRegisters<T, N>(2);
  template <typename T>
  static void makeInput(std::mt19937& rng, T* in) {
    if (kQuasiDefinite)
      fillQuasiDefinite(rng, in, N, K);
    else
      fillSpd(rng, in, N);
    fillSigned(rng, in + N * N, N);
  }
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    const Ldlt<T, N> ldlt(core::get<T, N, N>(in));
    out = core::put(ldlt.matrixL(), out);
    out = core::put(ldlt.vectorD(), out);
    out = core::put(ldlt.solve(core::get<T, N, 1>(in + N * N)), out);
    out = core::put(T(ldlt.negativePivots()), out);
    core::put(ldlt.ok() ? T(1) : T(0), out);
  }
};
/// LDLT of an SPD matrix.
template <int N>
using LdltCase = LdltCaseOf<N, false>;
/// LDLT of a quasi-definite matrix with (N + 1) / 2 positive pivots.
template <int N>
using LdltQuasiDefiniteCase = LdltCaseOf<N, true>;

/// Rotation vector -> matrix -> vector, for a generic, a tiny and a near-pi angle.
struct RotationVectorCase {
  static constexpr const char* kName = "rotationVector";
  static constexpr int kIn = 9, kOut = 3 * (9 + 3);
  template <typename T>
  static void makeInput(std::mt19937& rng, T* in) {
    fillRotationTriple(rng, in);
  }
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    GTO_UNROLL
    for (int k = 0; k < 3; ++k) {
      const Matrix<T, 3, 3> m = rotationMatrixFromVector(core::get<T, 3, 1>(in + 3 * k));
      out = core::put(m, out);
      out = core::put(rotationVectorFromMatrix(m), out);
    }
  }
};

/// Writes q as (w, x, y, z); returns the position after it.
template <typename T>
GTO_HD_INLINE T* putQuaternion(const Quaternion<T>& q, T* out) {
  out[0] = q.w();
  out[1] = q.x();
  out[2] = q.y();
  out[3] = q.z();
  return out + 4;
}

/// Unit quaternions: from rotation vectors and a matrix, product, conjugate, rotation of a
/// point, to matrix and rotation vector, normalization.
struct QuaternionCase {
  static constexpr const char* kName = "quaternion";
  static constexpr int kIn = 9 + 3, kOut = 4 * 6 + 3 + 9 + 3 + 3;
  template <typename T>
  static void makeInput(std::mt19937& rng, T* in) {
    fillRotationTriple(rng, in);
    fillSigned(rng, in + 9, 3);
  }
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    const auto q1 = Quaternion<T>::fromRotationVector(core::get<T, 3, 1>(in));
    const auto q2 = Quaternion<T>::fromRotationVector(core::get<T, 3, 1>(in + 3));
    const auto q3 = Quaternion<T>::fromRotationVector(core::get<T, 3, 1>(in + 6));
    out = putQuaternion(q1, out);
    out = putQuaternion(q1 * q2 * q3, out);
    out = putQuaternion(q3.conjugate(), out);
    out = putQuaternion(Quaternion<T>::fromRotationMatrix(rotationMatrixFromVector(core::get<T, 3, 1>(in + 6))), out);
    out = putQuaternion(Quaternion<T>::fromRotationMatrix(q1.toRotationMatrix()), out);
    out = putQuaternion(Quaternion<T>(T(2.5) * q1.w(), T(2.5) * q1.vec()).normalized(), out);
    out = core::put(q1.rotate(core::get<T, 3, 1>(in + 9)), out);
    out = core::put((q1 * q3).toRotationMatrix(), out);
    out = core::put((q1 * q2).toRotationVector(), out);
    out = core::put(q3.toRotationVector(), out);
  }
};

/// Rotation-vector kinematics matrices G(r) and G(r)^-1 at a generic, a tiny and a near-pi
/// angle.
struct RotationKinematicsCase {
  static constexpr const char* kName = "rotationKinematics";
  static constexpr int kIn = 9, kOut = 3 * 18;
  template <typename T>
  static void makeInput(std::mt19937& rng, T* in) {
    fillRotationTriple(rng, in);
  }
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    GTO_UNROLL
    for (int k = 0; k < 3; ++k) {
      const Vector<T, 3> r = core::get<T, 3, 1>(in + 3 * k);
      out = core::put(rotationVectorRateToBodyRate(r), out);
      out = core::put(bodyRateToRotationVectorRate(r), out);
    }
  }
};

#ifndef GTO_TEST_REDUCED_SIZES
/// Sizes for the factorizations: the small ones the models use, and up to 16.
template <template <int> class Case>
using FactorSizes = CaseList<Case<1>, Case<2>, Case<3>, Case<4>, Case<6>, Case<8>, Case<12>, Case<16>>;
/// Sizes of the quasi-definite LDLT cases (N >= 2: one positive and one negative pivot at least).
template <template <int> class Case>
using QuasiDefiniteSizes = CaseList<Case<2>, Case<3>, Case<6>, Case<12>, Case<16>>;
#else
/// Reduced sizes (see case.h): 1, 2, 3 and the maximum, 16.
template <template <int> class Case>
using FactorSizes = CaseList<Case<1>, Case<2>, Case<3>, Case<16>>;
/// Reduced quasi-definite sizes: the smallest, an odd one (K = 2 of 3) and the maximum.
template <template <int> class Case>
using QuasiDefiniteSizes = CaseList<Case<2>, Case<3>, Case<16>>;
#endif

}  // namespace decomp

/// Every decomposition and rotation case: the list the CUDA harness runs.
using DecompCases = typename ConcatCases<
    decomp::FactorSizes<decomp::LuCase>, decomp::FactorSizes<decomp::LltCase>,
    decomp::FactorSizes<decomp::LdltCase>,
    decomp::QuasiDefiniteSizes<decomp::LdltQuasiDefiniteCase>,
    CaseList<decomp::RotationVectorCase, decomp::QuaternionCase,
             decomp::RotationKinematicsCase>>::type;

}  // namespace gto::test
