/// @file
/// The exact nearest-tree search of Forest2D's grid on flat arrays, for the host and the
/// device alike: Forest2D answers its clearance queries with it, and the batch clearance
/// check (env/clearance_batch.h, the CUDA kernel and the CPU block runner) with the same
/// arrays copied, so a sample's clearance is the same double everywhere. The minimum of the
/// same surface distances is the brute-force scan's value bit for bit, in any order.
#pragma once

#include "gto/config.h"
#include "gto/env/clearance.h"
#include "gto/linalg/scalar_math.h"

namespace gto::env {

/// Forest2D's cell lists as flat arrays (pointers into its vectors or a device copy).
/// Trees are binned by the cell of their centre; those wider than 4 cells are scanned always.
struct ForestGridView {
  const double* bigX = nullptr;   ///< centres x of the big trees [m]
  const double* bigY = nullptr;   ///< centres y of the big trees [m]
  const double* bigR = nullptr;   ///< radii of the big trees [m]
  const int* bigIndex = nullptr;  ///< their indices among all trees (ascending)
  int bigCount = 0;               ///< number of big trees
  /// Cell (i, j) = j * nx + i holds entries cellStart[c] .. cellStart[c + 1] of the cell arrays.
  const int* cellStart = nullptr;
  const double* cellX = nullptr;   ///< centres x of the binned trees [m]
  const double* cellY = nullptr;   ///< centres y [m]
  const double* cellR = nullptr;   ///< radii [m]
  const int* cellIndex = nullptr;  ///< their indices among all trees (ascending within a cell)
  int binned = 0;                  ///< number of binned trees: cellStart[nx * ny]
  double x0 = 0, y0 = 0;           ///< the grid's lower corner [m]
  double cell = 1;                 ///< cell width [m]
  int nx = 0, ny = 0;              ///< cells along x and y (0: no binned trees)
  double eps = 0;                  ///< rounding margin of the ring bound [m]
  double smallMaxRadius = 0;       ///< largest binned radius [m]
};

/// Cell index of coordinate v along an axis of n cells, clamped into the grid.
GTO_HD_INLINE int gridCellIndex(double v, double origin, double cell, int n) {
  const double f = gto::floor((v - origin) / cell);
  return f < 0.0 ? 0 : (f > double(n - 1) ? n - 1 : int(f));
}

/// Smallest surface distance from (x, y) below `upper` and its tree: (upper, -1) if none is
/// nearer; ties go to the smallest index (a brute-force scan in index order gives the same).
/// Rings of cells around the point's, until the next ring cannot hold a nearer surface.
GTO_HD_INLINE void gridNearest(const ForestGridView& g, double x, double y, double upper, double* best, int* index) {
  *best = upper;
  *index = -1;
  const auto consider = [&](double d, int i) {
    if (d < *best || (d == *best && *index >= 0 && i < *index)) {
      *best = d;
      *index = i;
    }
  };
  for (int k = 0; k < g.bigCount; ++k) consider(circleSurfaceDistance(g.bigX[k], g.bigY[k], g.bigR[k], x, y), g.bigIndex[k]);
  if (g.nx <= 0 || g.ny <= 0 || g.binned == 0) return;
  const int ci = gridCellIndex(x, g.x0, g.cell, g.nx), cj = gridCellIndex(y, g.y0, g.cell, g.ny);
  const double tol = g.eps + 1e-12 * (gto::abs(x) + gto::abs(y));
  // Ring k: the cells at Chebyshev distance k from (ci, cj), walked as one sequence (rows
  // j = cj - k and cj + k, then columns i = ci - k and ci + k) so that the scan of a cell has
  // one call site and inlines on the device (no stack frame).
  for (int k = 0;; ++k) {
    if (k > 0) {
      // Every cell at Chebyshev distance >= k from (ci, cj) lies beyond one side of the block
      // of cells within k - 1; only sides with grid cells beyond them count. A tree centred
      // in such a cell is at least d away, so its surface at least d - smallMaxRadius.
      double d = 1e300;
      bool more = false;
      if (ci - k >= 0) {
        d = gto::min(d, x - (g.x0 + (ci - k + 1) * g.cell));
        more = true;
      }
      if (ci + k < g.nx) {
        d = gto::min(d, g.x0 + (ci + k) * g.cell - x);
        more = true;
      }
      if (cj - k >= 0) {
        d = gto::min(d, y - (g.y0 + (cj - k + 1) * g.cell));
        more = true;
      }
      if (cj + k < g.ny) {
        d = gto::min(d, g.y0 + (cj + k) * g.cell - y);
        more = true;
      }
      if (!more || d - g.smallMaxRadius - tol > *best) return;
    }
    const int cells = k == 0 ? 1 : 8 * k, row = 2 * k + 1;
    for (int t = 0; t < cells; ++t) {
      int i, j;
      if (t < row) {
        i = ci - k + t;
        j = cj - k;
      } else if (t < 2 * row) {
        i = ci - k + (t - row);
        j = cj + k;
      } else if (t < 2 * row + row - 2) {
        i = ci - k;
        j = cj - k + 1 + (t - 2 * row);
      } else {
        i = ci + k;
        j = cj - k + 1 + (t - 3 * row + 2);
      }
      if (i < 0 || i >= g.nx || j < 0 || j >= g.ny) continue;
      const int c = j * g.nx + i;
      for (int e = g.cellStart[c]; e < g.cellStart[c + 1]; ++e)
        consider(circleSurfaceDistance(g.cellX[e], g.cellY[e], g.cellR[e], x, y), g.cellIndex[e]);
    }
  }
}

/// Signed clearance [m] of (x, y) in the rectangle bounds[0..3] = (xmin, ymin, xmax, ymax) with
/// the grid's trees: Forest2D::clearance's value.
GTO_HD_INLINE double gridForestClearance(const double* bounds, const ForestGridView& g, double x, double y) {
  double best;
  int index;
  gridNearest(g, x, y, rectClearance(bounds[0], bounds[1], bounds[2], bounds[3], x, y), &best, &index);
  return best;
}

}  // namespace gto::env
