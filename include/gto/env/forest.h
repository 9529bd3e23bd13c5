/// @file
/// A 2-D forest: circular trees (cylinders seen from above) in a rectangle, with an exact
/// signed clearance query accelerated by a uniform grid, and seeded generation.
///
/// Obstacles are the trees and everything outside the rectangle. The clearance of a point
/// is the minimum over obstacles of the signed distance to each: exact wherever it is >= 0
/// (free space); inside an obstacle it is minus the deepest single penetration, which is
/// what an overlap of trees gives as well. Either way it is 1-Lipschitz in the position,
/// which is what the dense trajectory check (env/clearance.h) relies on.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace gto::env {

struct ForestGridView;  // env/forest_grid.h

/// A tree: a disc of the plane [m].
struct Tree {
  double x = 0;       ///< centre x [m]
  double y = 0;       ///< centre y [m]
  double radius = 0;  ///< radius [m], > 0
};

/// An axis-aligned rectangle [m]; non-empty means xmin < xmax and ymin < ymax.
struct Rect {
  double xmin = 0;  ///< lower x [m]
  double ymin = 0;  ///< lower y [m]
  double xmax = 0;  ///< upper x [m]
  double ymax = 0;  ///< upper y [m]
};

/// Circular trees in a rectangle; immutable after construction (the grid depends on it).
class Forest2D {
 public:
  /// Checks bounds and trees and builds the grid; throws std::invalid_argument naming the
  /// bad value (non-finite or empty bounds; tree i with a non-finite centre or a radius that
  /// is not positive and finite). Trees may overhang or lie outside the bounds.
  Forest2D(Rect bounds, std::vector<Tree> trees);

  /// The rectangle the free space lies in.
  const Rect& bounds() const { return bounds_; }
  /// The trees, in the order given.
  const std::vector<Tree>& trees() const { return trees_; }

  /// Signed distance [m] from (x, y) to the nearest obstacle (trees and the outside of the
  /// rectangle): negative inside a tree or outside the rectangle. Throws
  /// std::invalid_argument for a non-finite point.
  double clearance(double x, double y) const;
  /// Signed distance [m] to the nearest tree surface only; +infinity without trees.
  double treeClearance(double x, double y) const;
  /// Index of the tree whose surface is nearest (smallest |p - c| - r); -1 without trees.
  int nearestTree(double x, double y) const;
  /// The grid as flat arrays (pointers into this forest: valid while it lives), for
  /// gridNearest on the host or, copied, on the device (include env/forest_grid.h to use it).
  ForestGridView grid() const;

 private:
  /// Smallest surface distance below `upper` and its tree: (upper, -1) if none is nearer;
  /// ties go to the smallest index.
  void nearest(double x, double y, double upper, double* best, int* index) const;

  Rect bounds_;
  std::vector<Tree> trees_;
  // Cell lists of the trees by the cell of their centre: cell (i, j) is c = j * nx_ + i and
  // holds entries cellStart_[c] .. cellStart_[c + 1] of the cell* arrays (SoA for the scan).
  double gridX0_ = 0, gridY0_ = 0, cell_ = 1;
  int nx_ = 0, ny_ = 0;
  double eps_ = 0;             ///< rounding margin of the ring bound [m]
  double smallMaxRadius_ = 0;  ///< largest radius in the grid [m]
  std::vector<int> cellStart_;
  std::vector<double> cellX_, cellY_, cellR_;
  std::vector<int> cellIndex_;  ///< index into trees_
  std::vector<int> bigTrees_;   ///< trees too large for the grid (radius > 4 cells), scanned directly
  std::vector<double> bigX_, bigY_, bigR_;  ///< their centres and radii (SoA for the scan)
};

/// Parameters of a generated forest.
struct ForestParams {
  Rect bounds{0, 0, 100, 100};              ///< the rectangle; tree centres are drawn uniformly in it
  int trees = 150;                          ///< number of trees (used when density == 0)
  double density = 0;                       ///< trees per m^2; when > 0, round(density * area) trees
  double minRadius = 0.5;                   ///< smallest radius [m], > 0
  double maxRadius = 2.0;                   ///< largest radius [m], >= minRadius
  std::array<double, 2> clearStart{5, 5};   ///< centre of the start clearing [m]
  std::array<double, 2> clearGoal{95, 95};  ///< centre of the goal clearing [m]
  double clearRadius = 8.0;                 ///< no tree surface closer than this to either clearing centre [m]
  double minGap = 0.0;                      ///< free space between any two tree surfaces [m], >= 0
  std::uint64_t seed = 1;                   ///< seed of the std::mt19937_64 stream
  /// Consecutive rejected centres of one tree before generation gives up (bounds the run).
  int maxAttempts = 10000;
};

/// Largest number of trees generateForest places.
constexpr int kMaxGeneratedTrees = 1000000;

/// Number of trees the parameters ask for (trees, or round(density * area)); validates.
int requestedTreeCount(const ForestParams& p);

/// A forest drawn from the seed: per tree, a radius uniform in [minRadius, maxRadius], then
/// centres uniform in the bounds until one keeps clearRadius to both clearings and minGap
/// to every tree placed so far. The same parameters give the same forest on every platform
/// (mt19937_64 bits, our own bits-to-double mapping, fma for the decisions). Throws
/// std::invalid_argument for bad parameters and std::runtime_error when a tree cannot be
/// placed within maxAttempts draws.
Forest2D generateForest(const ForestParams& p);

}  // namespace gto::env
