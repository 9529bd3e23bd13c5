/// @file
/// Lu<T, N>: fixed-size LU factorization with partial (row) pivoting, P A = L U, for host
/// and device; solve, inverse, determinant, and a status instead of silent inf/NaN.
/// Lu<T, N, LuStorage::kCompact>: the same factor in fewer bytes, for solves only.
#pragma once

#include <cstdint>
#include <type_traits>

#include "gto/config.h"
#include "gto/linalg/factor_common.h"
#include "gto/linalg/matrix.h"
#include "gto/linalg/scalar_math.h"

namespace gto {

/// What an Lu keeps besides its packed factors and pivots.
enum class LuStorage : std::uint8_t {
  kFull,     ///< U's diagonal as is, its reciprocals beside it, the pivot ratio and the swap parity
  kCompact,  ///< U's diagonal replaced by its reciprocals, nothing else: no pivotRatio(), no determinant()
};

namespace detail {

/// The members a full Lu has and a compact one lacks (an empty base for the compact one).
template <typename T, int N, LuStorage S>
struct LuExtras {
  T invDiag_[N];     ///< 1 / u_kk, or 0 where u_kk == 0 (keeps solves finite).
  T pivotRatio_;     ///< min|u_kk| / max|u_kk|.
  bool swapParity_;  ///< Odd number of actual swaps: det changes sign.
};
/// A compact Lu keeps the reciprocals on U's diagonal and no ratio or parity.
template <typename T, int N>
struct LuExtras<T, N, LuStorage::kCompact> {};

}  // namespace detail

/// LU factorization with partial pivoting of a square N x N matrix: P A = L U, L unit lower
/// triangular, U upper triangular, P the row permutation (LAPACK getrf's choice of pivot:
/// the largest magnitude in the column, first one on ties, as Eigen's PartialPivLU).
///
/// Every loop's bounds are compile-time after unrolling the loops around it, and device code
/// unrolls them all, where the
/// data-dependent row swaps are selects over all candidate rows, so no index is a runtime
/// value: in a kernel the factors stay in registers (as long as N*N of them fit). Host and
/// device do the same arithmetic in the same order (swaps are exact either way).
/// Pivot test: the factorization reports kSingular when some |u_kk| <= relTol * max|a_ij|,
/// or when A has an inf or NaN entry. Row scaling matters to that test, as it does to partial pivoting itself.
/// LuStorage::kCompact stores 1 / u_kk in place of u_kk and drops the ratio and parity: a
/// 7 x 7 float factor takes 204 bytes instead of 240, for arrays of factors in a kernel's
/// shared memory; solve() does the same arithmetic either way (it multiplies by 1 / u_kk).
template <typename T, int N, LuStorage S = LuStorage::kFull>
class Lu : private detail::LuExtras<T, N, S> {
  static constexpr bool kCompact = S == LuStorage::kCompact;

 public:
  /// Default relative pivot tolerance: N machine epsilons.
  static constexpr T kDefaultRelTol = T(N) * Epsilon<T>::value;

  /// Not factored: status() is kSingular until a factored Lu is assigned (arrays of them).
  GTO_HD_INLINE Lu() : status_(std::uint8_t(FactorStatus::kSingular)), perm_(identityPerm()) {
    if constexpr (!kCompact) {
      this->pivotRatio_ = T(0);
      this->swapParity_ = false;
    }
  }

  /// Factors a; reports kSingular when a pivot is below relTol times the largest |a_ij|.
  GTO_HD explicit Lu(const Matrix<T, N, N>& a, T relTol = kDefaultRelTol) : lu_(a) { factorInPlace(relTol); }

  /// The matrix to factor, for filling in place (then factorInPlace()); after it, the factors.
  /// Saves a copy where the object lives in memory that is scarce (a kernel's shared memory).
  GTO_HD_INLINE Matrix<T, N, N>& storage() { return lu_; }

  /// Factors what storage() holds, in place; same result as constructing from it.
  GTO_HD_INLINE void factorInPlace(T relTol = kDefaultRelTol) {
    const Matrix<T, N, N>& a = lu_;
    // The pivot tolerance's scale, and a sum that is inf or NaN iff some entry is: a NaN
    // need not reach a pivot (pivot search skips it), so it is caught here.
    T maxAbsA = T(0), sumAbsA = T(0);
    GTO_FACTOR_UNROLL
    for (int k = 0; k < N * N; ++k) {
      maxAbsA = gto::abs(a[k]) > maxAbsA ? gto::abs(a[k]) : maxAbsA;
      sumAbsA += gto::abs(a[k]);
    }
    // A flag from here on, not the sum: in a kernel at its register limit the sum would stay
    // live (two registers in double) through the elimination below.
    const bool finite = sumAbsA - sumAbsA == T(0);
    T minPivot = T(0), maxPivot = T(0);
    bool parity = false;
    PermWord perm = identityPerm();

    GTO_FACTOR_UNROLL
    for (int k = 0; k < N; ++k) {
      // Pivot: the largest |a_ik| on or below the diagonal ('>' keeps the first on ties).
      int p = k;
      T best = gto::abs(lu_(k, k));
      GTO_FACTOR_UNROLL
      for (int i = k + 1; i < N; ++i) {
        if (gto::abs(lu_(i, k)) > best) {
          best = gto::abs(lu_(i, k));
          p = i;
        }
      }
      pivots_[k] = Index(p);
      parity = parity != (p != k);
      swapRows(lu_, k, p);  // whole rows, L's columns too, as getrf does
      // Eliminate below the pivot. A zero pivot means the whole column below is zero too
      // (it is the largest), so a zero reciprocal makes this step the exact no-op it should
      // be instead of 0 * inf = NaN.
      const T pivot = lu_(k, k);
      const T inv = pivot != T(0) ? T(1) / pivot : T(0);
      // Nothing reads u_kk after this step (later steps swap and update rows below k only),
      // so a compact factor can keep its reciprocal in its place.
      if constexpr (kCompact)
        lu_(k, k) = inv;
      else
        this->invDiag_[k] = inv;
      GTO_FACTOR_UNROLL
      for (int i = k + 1; i < N; ++i) {
        const T l = lu_(i, k) * inv;
        lu_(i, k) = l;
        GTO_FACTOR_UNROLL
        for (int j = k + 1; j < N; ++j) lu_(i, j) = gto::fmadd(-l, lu_(k, j), lu_(i, j));
      }
      const T absPivot = gto::abs(pivot);
      minPivot = (k == 0 || absPivot < minPivot) ? absPivot : minPivot;
      maxPivot = absPivot > maxPivot ? absPivot : maxPivot;
    }
    if constexpr (!kCompact) {
      this->pivotRatio_ = maxPivot > T(0) ? minPivot / maxPivot : T(0);
      this->swapParity_ = parity;
    }
    // The swaps composed, after the elimination (during it, the word would be one register
    // more at the kernel's peak): fields k and p of a word, by shifts (a register array
    // indexed by p would go to local memory on the GPU).
    if constexpr (N <= kMaxPermN) {
      GTO_FACTOR_UNROLL
      for (int k = 0; k < N; ++k) {
        const int p = pivots_[k];
        const PermWord d = ((perm >> (4 * k)) ^ (perm >> (4 * p))) & PermWord(15);
        perm ^= (d << (4 * k)) | (d << (4 * p));
      }
    }
    perm_ = perm;
    status_ = std::uint8_t((finite && minPivot > relTol * maxAbsA) ? FactorStatus::kOk : FactorStatus::kSingular);
  }

  /// How the factorization ended; kOk is needed for solve() and inverse() to mean anything.
  GTO_HD_INLINE FactorStatus status() const { return FactorStatus(status_); }
  /// True when status() is kOk.
  GTO_HD_INLINE bool ok() const { return status() == FactorStatus::kOk; }
  /// min|u_kk| / max|u_kk|: a cheap ill-conditioning indicator (not a bound on cond(A)).
  GTO_HD_INLINE T pivotRatio() const {
    static_assert(!kCompact, "a compact Lu keeps no pivot ratio");
    return this->pivotRatio_;
  }
  /// L (strictly below the diagonal, unit diagonal implied) and U (on and above) packed;
  /// compact storage: 1 / u_kk (0 where u_kk == 0) on the diagonal.
  GTO_HD_INLINE const Matrix<T, N, N>& packedLu() const { return lu_; }
  /// Row swapped with row k at step k (LAPACK's ipiv, zero-based): P is their product.
  GTO_HD_INLINE int pivot(int k) const { return pivots_[k]; }

  /// Row i of P A is row perm(i) of A: the swaps of pivot() composed (N <= 16).
  GTO_HD_INLINE int perm(int i) const {
    static_assert(N <= kMaxPermN, "the composed permutation is kept for N <= 16");
    return int((perm_ >> (4 * i)) & PermWord(15));
  }

  /// Solves A x = b for b given as b(i), i a runtime row index: b is read in pivot order
  /// (b(perm(i))), so where it lies in addressable memory (a kernel's shared memory) no
  /// register is permuted; solve() permutes by swaps, a select per candidate row on the
  /// device. The same values reach the same arithmetic: the result is solve()'s, bit for bit.
  template <typename B>
  GTO_HD_INLINE Vector<T, N> solveGathered(const B& b) const {
    Vector<T, N> x;
    GTO_FACTOR_UNROLL
    for (int i = 0; i < N; ++i) x[i] = b(perm(i));
    detail::forwardSubstitute(lu_, static_cast<const T*>(nullptr), x);
    detail::backSubstitute(lu_, invDiagOrNull(), x);
    return x;
  }

  /// Solves A X = B for X (B: N x C, each column a right-hand side).
  template <int C>
  GTO_HD Matrix<T, N, C> solve(const Matrix<T, N, C>& b) const {
    Matrix<T, N, C> x = b;
    // Apply P: the swaps in the order they were made.
    GTO_FACTOR_UNROLL
    for (int k = 0; k < N; ++k) swapRows(x, k, pivots_[k]);
    detail::forwardSubstitute(lu_, static_cast<const T*>(nullptr), x);  // unit lower L
    detail::backSubstitute(lu_, invDiagOrNull(), x);  // U (compact: null, the diagonal)
    return x;
  }

  /// A^-1, by solving against the identity.
  GTO_HD Matrix<T, N, N> inverse() const { return solve(Matrix<T, N, N>::identity()); }

  /// det(A) = (-1)^swaps * prod u_kk; exact zero when a pivot was zero, valid whatever status().
  GTO_HD T determinant() const {
    static_assert(!kCompact, "a compact Lu keeps no U diagonal or swap parity");
    T det = this->swapParity_ ? T(-1) : T(1);
    GTO_FACTOR_UNROLL
    for (int k = 0; k < N; ++k) det *= lu_(k, k);
    return det;
  }

 private:
  /// Swaps rows k and p >= k of m; p is a runtime value. In device code k is a constant
  /// (the caller's loop is unrolled) and the swap is a select over every candidate row
  /// i > k, so no index is a runtime value and m stays in registers; the host swaps directly.
  template <int C>
  GTO_HD_INLINE static void swapRows(Matrix<T, N, C>& m, int k, int p) {
#if defined(__CUDA_ARCH__)
    GTO_UNROLL
    for (int i = k + 1; i < N; ++i) {
      const bool take = (i == p);
      GTO_UNROLL
      for (int j = 0; j < C; ++j) {
        const T rowK = m(k, j);
        m(k, j) = take ? m(i, j) : rowK;
        m(i, j) = take ? rowK : m(i, j);
      }
    }
#else
    if constexpr (N > 1) {  // for N = 1, g++ cannot see that p == 0 and warns on m(p, j)
      if (p != k) {
        for (int j = 0; j < C; ++j) {
          const T rowK = m(k, j);
          m(k, j) = m(p, j);
          m(p, j) = rowK;
        }
      }
    }
#endif
  }

  /// A row index; one byte where N allows (arrays of these live in a kernel's shared memory).
  using Index = std::conditional_t<(N <= 127), std::int8_t, int>;
  /// Largest N whose composed permutation is kept: 4 bits a row in 64 bits.
  static constexpr int kMaxPermN = 16;
  /// The composed permutation, row i's source in bits 4 i .. 4 i + 3.
  using PermWord = std::conditional_t<(N <= 8), std::uint32_t, std::uint64_t>;
  /// The identity permutation as a PermWord (rows past kMaxPermN are not kept).
  GTO_HD_INLINE static constexpr PermWord identityPerm() {
    PermWord w = 0;
    for (int i = 0; i < N && i < kMaxPermN; ++i) w |= PermWord(i) << (4 * i);
    return w;
  }

  /// The stored reciprocals of a full factor (null for a compact one: they are on the diagonal).
  GTO_HD_INLINE const T* invDiagOrNull() const {
    if constexpr (kCompact)
      return nullptr;
    else
      return this->invDiag_;
  }

  // The bytes (the base's members first) pack without padding between the small ones.
  Matrix<T, N, N> lu_;   ///< L below the diagonal, U on and above (compact: 1 / u_kk on it).
  Index pivots_[N];      ///< LAPACK-style ipiv: step k swapped rows k and pivots_[k].
  std::uint8_t status_;  ///< a FactorStatus
  /// The swaps composed (perm()), for solveGathered(). The Dubins kernel reads neither, but
  /// without this member its float kernel ran 6% slower on an H200 (59.75 / 59.23 ms against
  /// 56.06 / 56.39 for 10^5 edges at N = 32, the same bits; ptxas scheduled it differently).
  PermWord perm_;
};

}  // namespace gto
