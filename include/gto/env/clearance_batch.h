/// @file
/// Dense clearance checks of many trajectories at once, on the backend that solved them:
/// the CPU (one thread or several) or the GPU (cuda/cuda_clearance.h).
///
/// Every checker returns exactly what trajectoryClearance returns, bit for bit: the host packs
/// each interval's Bezier control points with std::cos/std::sin (as trajectoryClearance does),
/// and the block-phased check below then does the same IEEE operations in the same order on
/// either side (the CUDA file is compiled without FMA contraction). The block check searches
/// the trees with Forest2D's own grid (env/forest_grid.h), so every sample's clearance is
/// the host's value: the same surface distances, and their minimum is exact in any order.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "gto/colloc/edge.h"
#include "gto/config.h"
#include "gto/env/clearance.h"
#include "gto/env/forest.h"
#include "gto/env/forest_grid.h"
#include "gto/linalg/core.h"
#include "gto/span.h"

namespace gto::env {

/// One interval of a trajectory, packed for the block check.
struct PackedInterval {
  double bx[4];  ///< Bezier control points, x [m]
  double by[4];  ///< Bezier control points, y [m]
  double t0;     ///< time of its first knot [s]
  double h;      ///< duration [s], > 0
};

/// A forest as flat arrays (host or device memory): its bounds and its grid of trees.
struct FlatForest {
  const double* bounds = nullptr;  ///< xmin, ymin, xmax, ymax
  ForestGridView grid;             ///< the trees, as Forest2D's grid
};

/// Host copy of a forest's flat arrays (what FlatForest points into): the doubles and the
/// ints of the grid each in one vector, in the order flatForestView() reads them.
struct FlatForestData {
  std::vector<double> bounds;  ///< xmin, ymin, xmax, ymax
  std::vector<double> reals;   ///< big x, y, r, then binned x, y, r
  std::vector<int> ints;       ///< big indices, cell starts, binned indices
  ForestGridView shape;        ///< the grid's scalars and counts (its pointers unused)
  /// Views of the vectors above.
  FlatForest view() const;
};

/// The forest's bounds and grid as flat arrays.
FlatForestData flatten(const Forest2D& forest);

/// The FlatForest of data's shape over copies of its arrays at bounds, reals and ints (host
/// or device memory laid out as in FlatForestData).
FlatForest flatForestView(const ForestGridView& shape, const double* bounds, const double* reals, const int* ints);

/// Width of the block check's reduction: bound, smallest sample, its time, slack, samples,
/// the interval of the smallest sample.
constexpr int kClearanceReduceWidth = 6;

/// The block-phased check of one trajectory's count >= 1 intervals: thread t takes intervals
/// t, t + T, ...; one block reduction (partial: threads * kClearanceReduceWidth doubles).
/// Returns (bound, smallest sample, its time, largest slack, samples, its interval) as
/// trajectoryClearance folds them; ties of the smallest sample go to the earlier interval, as
/// there (a knot is sampled by both of its intervals).
template <typename Exec>
GTO_HD Vector<double, kClearanceReduceWidth> blockTrajectoryClearance(const Exec& ex, const PackedInterval* iv,
                                                                       int count, const FlatForest& f,
                                                                       double maxStep, double* partial) {
  Vector<double, kClearanceReduceWidth> init;
  init[0] = 0;
  init[1] = 0;
  init[2] = 0;
  init[3] = 0;
  init[4] = -1;  // no item yet (samples >= 2 for any item)
  init[5] = 0;
  return ex.reduce(
      count, init, partial,
      [&](int i) {
        const PackedInterval& p = iv[i];
        const auto clear = [&f](double x, double y) { return gridForestClearance(f.bounds, f.grid, x, y); };
        const int m = intervalSubdivisions(bezierSpeedBound(p.bx, p.by, p.h), p.h, maxStep);
        const IntervalClearance<double> ic = intervalClearance(p.bx, p.by, p.h, m, clear);
        Vector<double, kClearanceReduceWidth> v;
        v[0] = ic.bound;
        v[1] = ic.minSample;
        v[2] = p.t0 + ic.sMin * p.h;
        v[3] = ic.slack;
        v[4] = double(m + 1);
        v[5] = double(i);
        return v;
      },
      [](Vector<double, kClearanceReduceWidth>& acc, const Vector<double, kClearanceReduceWidth>& v) {
        if (!(v[4] > 0)) return;  // an empty partial
        if (!(acc[4] > 0)) {
          acc = v;
          return;
        }
        acc[0] = gto::min(acc[0], v[0]);
        if (v[1] < acc[1] || (v[1] == acc[1] && v[5] < acc[5])) {
          acc[1] = v[1];
          acc[2] = v[2];
          acc[5] = v[5];
        }
        acc[3] = gto::max(acc[3], v[3]);
        acc[4] += v[4];
      });
}

/// Checks a trajectory as trajectoryClearance does (throws the same std::invalid_argument) and
/// appends its intervals to out; a single pose appends none.
void packIntervals(const Trajectory& trajectory, std::vector<PackedInterval>* out);

/// Writes the states.size() - 1 >= 1 intervals of a trajectory that checkClearanceInput
/// accepts to out[0 ..], unchecked: for callers that validate first and pack in parallel
/// straight into their staging buffers. The same values as packIntervals.
void packIntervalsUnchecked(const Trajectory& trajectory, PackedInterval* out);

/// Throws std::invalid_argument for margin < 0 or maxStep < 0 (or not finite): the checks every
/// BatchClearance::check() makes before anything else.
void checkBatchClearanceArgs(double margin, double maxStep);

/// Turns a block check's fold into trajectoryClearance's report.
ClearanceReport clearanceReportOf(const Vector<double, kClearanceReduceWidth>& fold, double margin);

/// One trajectory's outcome in a batch: its report, or why it could not be checked.
struct BatchClearanceResult {
  ClearanceReport report;  ///< valid when error is empty
  std::string error;       ///< trajectoryClearance's std::invalid_argument message, if it threw
};

/// Many dense checks against one forest, on some backend.
class BatchClearance {
 public:
  /// Virtual: owned through the base.
  virtual ~BatchClearance() = default;
  /// "serial", "parallel" or "cuda".
  virtual const char* name() const = 0;
  /// One result per trajectory, identical to trajectoryClearance(forest, *t, margin, maxStep)
  /// (maxStep 0: the default); a null pointer or a trajectory the check rejects gets an error.
  /// Throws std::invalid_argument for margin < 0 or maxStep < 0 (or not finite).
  virtual std::vector<BatchClearanceResult> check(Span<const Trajectory* const> trajectories, double margin,
                                                  double maxStep) = 0;
  /// Seconds that all check() calls so far spent on a device (upload, kernel, download), so
  /// that a caller can tell the device's share of a check from the host's; 0 on the host.
  virtual double deviceSeconds() const { return 0.0; }
};

/// The host's checker: trajectoryClearance (with the forest's grid) on `threads` threads
/// (0: all cores, 1: the calling thread only). The forest must outlive it.
std::unique_ptr<BatchClearance> makeCpuClearance(const Forest2D& forest, unsigned threads);

}  // namespace gto::env
