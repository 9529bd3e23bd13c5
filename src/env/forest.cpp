// Forest2D: validation, the cell-list grid and its exact ring search; seeded generation.
#include "gto/env/forest.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>

#include "gto/env/clearance.h"
#include "gto/env/forest_grid.h"

namespace gto::env {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A number for a message: up to 10 significant digits.
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string rectText(const Rect& r) {
  return "[" + num(r.xmin) + ", " + num(r.ymin) + ", " + num(r.xmax) + ", " + num(r.ymax) + "]";
}

/// Throws unless the rectangle is finite and non-empty with a finite width and height.
void checkRect(const Rect& r, const std::string& what) {
  if (!std::isfinite(r.xmin) || !std::isfinite(r.ymin) || !std::isfinite(r.xmax) || !std::isfinite(r.ymax))
    throw std::invalid_argument(what + " " + rectText(r) + " is not finite");
  if (!(r.xmin < r.xmax) || !(r.ymin < r.ymax))
    throw std::invalid_argument(what + " " + rectText(r) + " is empty: needs xmin < xmax and ymin < ymax");
  if (!std::isfinite(r.xmax - r.xmin) || !std::isfinite(r.ymax - r.ymin))
    throw std::invalid_argument(what + " " + rectText(r) + " is too large: its width or height overflows");
}

/// A uniform grid of square cells over a box, sized for about `count` items: about one
/// item per cell, at least minCell wide, and never more than O(count) cells however
/// elongated the box is.
struct GridShape {
  double x0 = 0, y0 = 0, cell = 1;
  int nx = 1, ny = 1;
};

GridShape makeGrid(double x0, double y0, double w, double h, std::size_t count, double minCell) {
  const double n = static_cast<double>(std::max<std::size_t>(count, 1));
  const double cap = 4 * n + 64;  // most cells along one side
  GridShape g;
  g.x0 = x0;
  g.y0 = y0;
  g.cell = std::max({std::sqrt(w) * std::sqrt(h) / std::sqrt(n), w / cap, h / cap, minCell});
  g.nx = static_cast<int>(std::min(std::floor(w / g.cell) + 1, cap + 1));
  g.ny = static_cast<int>(std::min(std::floor(h / g.cell) + 1, cap + 1));
  return g;
}


}  // namespace

Forest2D::Forest2D(Rect bounds, std::vector<Tree> trees) : bounds_(bounds), trees_(std::move(trees)) {
  checkRect(bounds_, "Forest2D: bounds");
  if (trees_.size() > static_cast<std::size_t>(INT_MAX / 16))
    throw std::invalid_argument("Forest2D: " + std::to_string(trees_.size()) + " trees are too many");
  for (std::size_t i = 0; i < trees_.size(); ++i) {
    const Tree& t = trees_[i];
    if (!std::isfinite(t.x) || !std::isfinite(t.y))
      throw std::invalid_argument("Forest2D: tree " + std::to_string(i) + ": centre (" + num(t.x) + ", " + num(t.y) +
                                  ") is not finite");
    if (!(t.radius > 0) || !std::isfinite(t.radius))
      throw std::invalid_argument("Forest2D: tree " + std::to_string(i) + ": radius " + num(t.radius) +
                                  " must be positive and finite");
  }
  if (trees_.empty()) return;

  // The grid covers the bounds and every centre (trees may lie outside the bounds).
  double xmin = bounds_.xmin, ymin = bounds_.ymin, xmax = bounds_.xmax, ymax = bounds_.ymax;
  for (const Tree& t : trees_) {
    xmin = std::min(xmin, t.x);
    ymin = std::min(ymin, t.y);
    xmax = std::max(xmax, t.x);
    ymax = std::max(ymax, t.y);
  }
  if (!std::isfinite(xmax - xmin) || !std::isfinite(ymax - ymin))
    throw std::invalid_argument("Forest2D: tree coordinates span too far: their extent overflows");
  const GridShape g = makeGrid(xmin, ymin, xmax - xmin, ymax - ymin, trees_.size(), 0.0);
  gridX0_ = g.x0;
  gridY0_ = g.y0;
  cell_ = g.cell;
  nx_ = g.nx;
  ny_ = g.ny;
  // Rounding of cell indices near cell edges is covered by this margin in the ring bound.
  eps_ = 1e-12 * (std::abs(gridX0_) + std::abs(gridY0_) + (nx_ + ny_ + 2) * cell_);

  // Trees much larger than a cell would force the ring search out to their radius for every
  // query; they are few (each covers many cells' worth of area) and are checked directly.
  const double bigRadius = 4 * cell_;
  std::vector<int> cellOf(trees_.size(), -1);
  cellStart_.assign(static_cast<std::size_t>(nx_) * ny_ + 1, 0);
  for (std::size_t i = 0; i < trees_.size(); ++i) {
    const Tree& t = trees_[i];
    if (t.radius > bigRadius) {
      bigTrees_.push_back(static_cast<int>(i));
      bigX_.push_back(t.x);
      bigY_.push_back(t.y);
      bigR_.push_back(t.radius);
      continue;
    }
    smallMaxRadius_ = std::max(smallMaxRadius_, t.radius);
    const int c = gridCellIndex(t.y, gridY0_, cell_, ny_) * nx_ + gridCellIndex(t.x, gridX0_, cell_, nx_);
    cellOf[i] = c;
    ++cellStart_[c + 1];
  }
  for (std::size_t c = 1; c < cellStart_.size(); ++c) cellStart_[c] += cellStart_[c - 1];
  const std::size_t small = static_cast<std::size_t>(cellStart_.back());
  cellX_.resize(small);
  cellY_.resize(small);
  cellR_.resize(small);
  cellIndex_.resize(small);
  std::vector<int> fill(cellStart_.begin(), cellStart_.end() - 1);
  for (std::size_t i = 0; i < trees_.size(); ++i) {
    if (cellOf[i] < 0) continue;
    const int k = fill[cellOf[i]]++;  // ascending tree index within a cell
    cellX_[k] = trees_[i].x;
    cellY_[k] = trees_[i].y;
    cellR_[k] = trees_[i].radius;
    cellIndex_[k] = static_cast<int>(i);
  }
}

ForestGridView Forest2D::grid() const {
  ForestGridView g;
  g.bigX = bigX_.data();
  g.bigY = bigY_.data();
  g.bigR = bigR_.data();
  g.bigIndex = bigTrees_.data();
  g.bigCount = static_cast<int>(bigTrees_.size());
  g.cellStart = cellStart_.data();
  g.cellX = cellX_.data();
  g.cellY = cellY_.data();
  g.cellR = cellR_.data();
  g.cellIndex = cellIndex_.data();
  g.binned = static_cast<int>(cellX_.size());
  g.x0 = gridX0_;
  g.y0 = gridY0_;
  g.cell = cell_;
  g.nx = cellStart_.empty() ? 0 : nx_;
  g.ny = cellStart_.empty() ? 0 : ny_;
  g.eps = eps_;
  g.smallMaxRadius = smallMaxRadius_;
  return g;
}

void Forest2D::nearest(double x, double y, double upper, double* best, int* index) const {
  gridNearest(grid(), x, y, upper, best, index);
}

namespace {

void checkPoint(double x, double y, const char* what) {
  if (!std::isfinite(x) || !std::isfinite(y))
    throw std::invalid_argument(std::string("Forest2D::") + what + ": point (" + num(x) + ", " + num(y) +
                                ") is not finite");
}

}  // namespace

double Forest2D::clearance(double x, double y) const {
  checkPoint(x, y, "clearance");
  const double rect = rectClearance(bounds_.xmin, bounds_.ymin, bounds_.xmax, bounds_.ymax, x, y);
  double best;
  int index;
  nearest(x, y, rect, &best, &index);  // the rectangle's value prunes the search
  return best;
}

double Forest2D::treeClearance(double x, double y) const {
  checkPoint(x, y, "treeClearance");
  double best;
  int index;
  nearest(x, y, kInf, &best, &index);
  return best;
}

int Forest2D::nearestTree(double x, double y) const {
  checkPoint(x, y, "nearestTree");
  double best;
  int index;
  nearest(x, y, kInf, &best, &index);
  return index;
}

// ---- Generation -----------------------------------------------------------------------------

int requestedTreeCount(const ForestParams& p) {
  checkRect(p.bounds, "ForestParams::bounds");
  auto bad = [](const std::string& field, double v, const std::string& need) {
    throw std::invalid_argument("ForestParams::" + field + " = " + num(v) + ": " + need);
  };
  if (!(p.density >= 0) || !std::isfinite(p.density)) bad("density", p.density, "must be >= 0 and finite");
  if (p.density > 0) {
    const double area = (p.bounds.xmax - p.bounds.xmin) * (p.bounds.ymax - p.bounds.ymin);
    const double count = std::round(p.density * area);
    if (!(count <= kMaxGeneratedTrees))
      bad("density", p.density,
          "asks for " + num(count) + " trees in this area, more than " + std::to_string(kMaxGeneratedTrees));
    return static_cast<int>(count);
  }
  if (p.trees < 0 || p.trees > kMaxGeneratedTrees)
    bad("trees", p.trees, "must be in 0.." + std::to_string(kMaxGeneratedTrees));
  return p.trees;
}

namespace {

/// A double uniform in [0, 1) from the top 53 bits: exact, the same on every platform
/// (std::uniform_real_distribution's algorithm is left to the implementation).
double unitFromBits(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

/// lo + (hi - lo) u, rounded once (fma): no contraction choice of a compiler can change it.
double lerp(double lo, double hi, double u) { return std::fma(hi - lo, u, lo); }

/// Squared distance, rounded the same way everywhere (fma again).
double dist2(double ax, double ay, double bx, double by) {
  const double dx = ax - bx, dy = ay - by;
  return std::fma(dx, dx, dy * dy);
}

}  // namespace

Forest2D generateForest(const ForestParams& p) {
  const int count = requestedTreeCount(p);
  auto bad = [](const std::string& field, double v, const std::string& need) {
    throw std::invalid_argument("ForestParams::" + field + " = " + num(v) + ": " + need);
  };
  if (!(p.minRadius > 0) || !std::isfinite(p.minRadius)) bad("minRadius", p.minRadius, "must be positive and finite");
  if (!(p.maxRadius >= p.minRadius) || !std::isfinite(p.maxRadius))
    bad("maxRadius", p.maxRadius, "must be finite and >= minRadius (" + num(p.minRadius) + ")");
  for (int k = 0; k < 2; ++k) {
    if (!std::isfinite(p.clearStart[k]))
      bad("clearStart[" + std::to_string(k) + "]", p.clearStart[k], "must be finite");
    if (!std::isfinite(p.clearGoal[k])) bad("clearGoal[" + std::to_string(k) + "]", p.clearGoal[k], "must be finite");
  }
  if (!(p.clearRadius >= 0) || !std::isfinite(p.clearRadius))
    bad("clearRadius", p.clearRadius, "must be >= 0 and finite");
  if (!(p.minGap >= 0) || !std::isfinite(p.minGap)) bad("minGap", p.minGap, "must be >= 0 and finite");
  if (p.maxAttempts < 1) bad("maxAttempts", p.maxAttempts, "must be at least 1");
  const double reach = 2 * p.maxRadius + p.minGap;  // largest centre distance of a conflict
  if (!std::isfinite(reach) || !std::isfinite(p.maxRadius + p.clearRadius))
    bad("maxRadius", p.maxRadius, "too large together with minGap and clearRadius");

  const Rect& b = p.bounds;
  // Placed trees by cell; cells at least `reach` wide (with a rounding margin), so any
  // conflict of a candidate lies in its 3 x 3 block of cells.
  const GridShape g = makeGrid(b.xmin, b.ymin, b.xmax - b.xmin, b.ymax - b.ymin, static_cast<std::size_t>(count),
                               reach * (1 + 1e-9) + 1e-300);
  std::vector<int> head(static_cast<std::size_t>(g.nx) * g.ny, -1), next;
  std::vector<Tree> trees;
  trees.reserve(count);
  next.reserve(count);

  std::mt19937_64 rng(p.seed);
  for (int n = 0; n < count; ++n) {
    Tree t;
    t.radius = lerp(p.minRadius, p.maxRadius, unitFromBits(rng()));
    const double clear = t.radius + p.clearRadius;
    bool placed = false;
    for (int attempt = 0; attempt < p.maxAttempts && !placed; ++attempt) {
      t.x = lerp(b.xmin, b.xmax, unitFromBits(rng()));
      t.y = lerp(b.ymin, b.ymax, unitFromBits(rng()));
      if (dist2(t.x, t.y, p.clearStart[0], p.clearStart[1]) < clear * clear) continue;
      if (dist2(t.x, t.y, p.clearGoal[0], p.clearGoal[1]) < clear * clear) continue;
      const int ci = gridCellIndex(t.x, g.x0, g.cell, g.nx), cj = gridCellIndex(t.y, g.y0, g.cell, g.ny);
      bool free = true;
      for (int j = std::max(cj - 1, 0); free && j <= std::min(cj + 1, g.ny - 1); ++j)
        for (int i = std::max(ci - 1, 0); free && i <= std::min(ci + 1, g.nx - 1); ++i)
          for (int k = head[static_cast<std::size_t>(j) * g.nx + i]; k >= 0; k = next[k]) {
            const double need = t.radius + trees[k].radius + p.minGap;
            if (dist2(t.x, t.y, trees[k].x, trees[k].y) < need * need) {
              free = false;
              break;
            }
          }
      if (!free) continue;
      const std::size_t c = static_cast<std::size_t>(cj) * g.nx + ci;
      next.push_back(head[c]);
      head[c] = static_cast<int>(trees.size());
      trees.push_back(t);
      placed = true;
    }
    if (!placed)
      throw std::runtime_error("generateForest: placed only " + std::to_string(n) + " of " + std::to_string(count) +
                               " trees: tree " + std::to_string(n) + " (radius " + num(t.radius) +
                               " m) found no free spot in " + std::to_string(p.maxAttempts) + " draws (seed " +
                               std::to_string(p.seed) + "); ask for fewer or smaller trees, a smaller minGap " +
                               "or clearRadius, or larger bounds");
  }
  return Forest2D(b, std::move(trees));
}

}  // namespace gto::env
