/// @file
/// Bordered block-tridiagonal linear systems, the shape of a collocation KKT matrix:
///
///   [ D_0  L_1^T                 b_0 ] [x_0]   [r_0]
///   [ L_1  D_1   L_2^T           b_1 ] [x_1]   [r_1]
///   [      ...   ...    ...      ... ] [...] = [...]
///   [            L_n    D_n      b_n ] [x_n]   [r_n]
///   [ b_0^T ...         b_n^T    d   ] [x_h]   [r_h]
///
/// D_j symmetric (B x B), L_j couples block j with block j-1, b is the column of one
/// global variable (the interval length h). Solved by block LU (block Thomas) with each
/// pivot block factored by LU with partial pivoting, then the border by its 1 x 1 Schur
/// complement: O(n B^3) work and memory, no dense solve. The pivots P_j are Schur
/// complements of leading principal submatrices; for a KKT ordered stage by stage (each
/// stage's constraints before the variables they determine) these are KKT matrices of
/// the truncated problems, nonsingular whenever those are.
#pragma once

#include "gto/config.h"
#include "gto/linalg/lu.h"
#include "gto/linalg/core.h"

namespace gto {

/// Block Thomas factorization and solves of a bordered block-tridiagonal matrix.
/// Arrays are indexed by block, 0..n; L[0] is not read. Storage belongs to the caller.
/// Columns 0..C0-1 of every L_j must be zero (C0 = 0: no assumption): then only rows and
/// columns C0.. of P_{j-1}^-1 enter the Schur complements, which saves C0 of the B
/// right-hand sides per block. (The collocation KKT has C0 = 3: a stage's multipliers
/// never couple with the next stage.)
template <typename T, int B, int C0 = 0>
struct BorderedBlockTridiag {
  static_assert(C0 >= 0 && C0 < B, "coupling columns must be a tail of the block");
  /// Width of the coupling.
  static constexpr int kW = B - C0;

  /// Pivot test of the blocks, relative to their largest entry: eps^2, far below Lu's
  /// default. Interior-point blocks mix barrier terms near 1/mu with O(1) Jacobians, and
  /// partial pivoting is backward stable whatever their conditioning, so only pivots that
  /// are zero for all practical purposes count as singular.
  static constexpr T kPivotTol = Epsilon<T>::value * Epsilon<T>::value;

  /// Factors the block part: P[j] = D_j - L_j P_{j-1}^-1 L_j^T. False if a pivot block is
  /// singular (then P is partly written and must not be used).
  static bool factor(int n, const Matrix<T, B, B>* D, const Matrix<T, B, B>* L, Lu<T, B>* P) {
    P[0] = Lu<T, B>(D[0], kPivotTol);
    if (!P[0].ok()) return false;
    Matrix<T, B, kW> unit = Matrix<T, B, kW>::zero();
    for (int k = 0; k < kW; ++k) unit(C0 + k, k) = T(1);
    for (int j = 1; j <= n; ++j) {
      // X = the trailing kW columns of P_{j-1}^-1, so L P^-1 L^T = Lw Xw Lw^T.
      const Matrix<T, B, kW> x = P[j - 1].solve(unit);
      const Matrix<T, kW, kW> xw = x.template block<C0, 0, kW, kW>();
      const Matrix<T, B, kW> lw = L[j].template block<0, C0, B, kW>();
      const Matrix<T, B, kW> lx = lw * xw;
      const Matrix<T, B, B> pj = D[j] - lx * lw.transpose();
      P[j] = Lu<T, B>(pj, kPivotTol);
      if (!P[j].ok()) return false;
    }
    return true;
  }

  /// Solves the block part for C right-hand sides, in place (x overwrites r).
  template <int C>
  static void solve(int n, const Matrix<T, B, B>* L, const Lu<T, B>* P, Matrix<T, B, C>* r) {
    for (int j = 1; j <= n; ++j) {
      const Matrix<T, B, C> y = P[j - 1].solve(r[j - 1]);
      const Matrix<T, kW, C> yw = y.template block<C0, 0, kW, C>();
      r[j] = r[j] - L[j].template block<0, C0, B, kW>() * yw;
    }
    r[n] = P[n].solve(r[n]);
    for (int j = n - 1; j >= 0; --j)
      r[j] = P[j].solve(Matrix<T, B, C>(r[j] - L[j + 1].transpose() * r[j + 1]));
  }
};

}  // namespace gto
