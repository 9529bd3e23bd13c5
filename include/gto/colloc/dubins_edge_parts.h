/// @file
/// The two per-edge computations that the CUDA backend moves from its host to the device,
/// written once for both: the analytic warm start's knots (sampled from its Dubins path) and
/// the final knots' defects recomputed in double. The host (dubins_edge.cpp) and the kernels
/// (cuda/dubins_kernel.cu, no FMA contraction) run the same operations, so the knots and the
/// defects are the same bits on both sides. Registers only: no runtime-indexed arrays.
#pragma once

#include <cmath>

#include "gto/colloc/dubins_interval.h"
#include "gto/linalg/core.h"
#include "gto/linalg/sincos.h"
#include "gto/models/dubins_path.h"

namespace gto {

/// What a start is short of its mesh and knots: the NLP's per-start data and the initial
/// interval length.
template <typename T>
struct EdgeStartHead {
  Vector<T, 3> start;         ///< start pose (normalized)
  Vector<T, 3> goal;          ///< goal pose, heading on the branch the guess ends on
  T hMin = T(0);              ///< lower bound of the interval length
  T h0 = T(0);                ///< initial interval length
  T mu0 = T(0.1);             ///< initial barrier parameter
  bool centralStart = false;  ///< bound multipliers start on the central path
};

/// The analytic warm start of a normalized edge (start at the origin, rho = 1): knot k lies at
/// arclength len * frac_k along path, with the path's turn rate over its cell
/// (dubinsWarmStartKnot).
template <typename T>
struct DubinsWarmPath {
  DubinsPath<T> path;  ///< the shortest path from (0, 0, th0), rho = 1
  T th0 = T(0);        ///< start heading
  T len = T(0);        ///< the length sampled: the path's, at least 1e-3
};

/// The knots of a warm path: DubinsPathSampler's poses (the poses at the segment starts
/// once, then an advance a knot) with the turn rates of their segments (knot), and the
/// path's turn rate averaged between two arclengths (meanTurn).
template <typename T>
class DubinsWarmSampler {
 public:
  /// Sampler of wp.
  GTO_HD_INLINE explicit DubinsWarmSampler(const DubinsWarmPath<T>& wp)
      : wp_(wp), poses_(wp.path, Vector<T, 3>(T(0), T(0), wp.th0)) {}

  /// Knot at time fraction f: (x, y, theta) at arclength len * f, and the turn rate of the
  /// segment containing it (the last one at and beyond the end).
  GTO_HD_INLINE Vector<T, 4> knot(T f) const {
    const DubinsPath<T>& p = wp_.path;
    const T s = wp_.len * f;
    const Vector<T, 3> q = poses_.at(s);
    // The turn rate: the segment where the running sum of lengths first exceeds s (a test of
    // its own, kept as the warm start always made it; at a segment's end it may differ from
    // the segment at() advanced along).
    int turnSeg = 2;
    T acc = T(0);
    GTO_UNROLL
    for (int k = 0; k < 3; ++k) {
      acc += p.seg[k];
      if (turnSeg == 2 && k < 2 && s < acc) turnSeg = k;
    }
    return Vector<T, 4>(q.template ve<0>(), q.template ve<1>(), q.template ve<2>(), T(dubinsTurn(p.word, turnSeg)));
  }

  /// The length sampled (DubinsWarmPath::len).
  GTO_HD_INLINE T length() const { return wp_.len; }

  /// The path's turn rate averaged over the arclength from len * fa to len * fb, for
  /// 0 <= fa < fb (the last segment goes on beyond the path's end, which len may pass):
  /// exactly +-1 or 0 inside one segment.
  GTO_HD_INLINE T meanTurn(T fa, T fb) const {
    const DubinsPath<T>& p = wp_.path;
    const T a = wp_.len * fa, b = wp_.len * fb;
    T acc = T(0), turn = T(0);
    GTO_UNROLL
    for (int k = 0; k < 3; ++k) {
      const T lo = a > acc ? a : acc;
      acc += p.seg[k];
      const T hi = k == 2 || b < acc ? b : acc;
      const int d = dubinsTurn(p.word, k);
      // Adding or subtracting the overlap (d is -1, 0 or 1): no product to round.
      if (hi > lo) turn = d > 0 ? turn + (hi - lo) : d < 0 ? turn - (hi - lo) : turn;
    }
    return turn / (b - a);
  }

 private:
  DubinsWarmPath<T> wp_;
  DubinsPathSampler<T> poses_;
};

/// Longest knot cell (normalized arclength) whose turn rate the warm start averages (see
/// dubinsWarmStartKnot). Longer cells keep their segment's rate: at N = 8 the average cost
/// float 0.5% of its edges (cells of up to 2.5, where the mesh is far from the path anyway).
/// The end knots' cells are half an interval, so with intervals of 0.5 to 1 only they are
/// averaged. At N = 1024 in float, where 94% of bench_trajopt's pairs converge at all, the
/// average moved that to 93% (942 -> 931 of 1,000; double: 1,000 of 1,000 either way).
constexpr double kDubinsWarmTurnCell = 0.5;

/// Knot k (0..n) of a warm start from its sampler and the knots' time fractions frac[0..n]:
/// the pose at frac[k], with the end poses replaced by the NLP's start and goal (the goal's
/// heading on its branch), and the turn rate averaged over the knot's cell, from the middle of
/// the interval before to the middle of the interval after (the path's ends at k = 0 and n),
/// where that cell is at most kDubinsWarmTurnCell long. Why the average: u is linear between
/// knots, so with the segment's own rate (+-1 on either side of a switch from one arc to the
/// other) the interval holding a switch has a heading defect of up to h, and the first Newton
/// steps crawl (fraction to the boundary) while they remove it. The cell average halves that
/// defect and shares it with the next interval. With the warm start's smaller bound push
/// (kDubinsCentralPushDefect), on bench_trajopt's 1,000 pairs in float at N = 32, the most Newton
/// iterations an edge took went from 15 to 8 (mean 5.7 to 4.5).
template <typename T>
GTO_HD_INLINE Vector<T, 4> dubinsWarmStartKnot(const DubinsWarmSampler<T>& sampler, int k, int n, const T* frac,
                                               const Vector<T, 3>& start, const Vector<T, 3>& goal) {
  Vector<T, 4> w = sampler.knot(frac[k]);
  const T fa = k > 0 ? T(0.5) * (frac[k - 1] + frac[k]) : T(0);
  const T fb = k < n ? T(0.5) * (frac[k] + frac[k + 1]) : T(1);
  const T cell = (fb - fa) * sampler.length();
  if (cell > T(0) && cell <= T(kDubinsWarmTurnCell)) w.template ve<3>() = sampler.meanTurn(fa, fb);
  if (k == 0) w.template segment<0, 3>() = start;
  if (k == n) w.template segment<0, 3>() = goal;
  return w;
}

/// The largest |defect| of a solution's intervals, recomputed in double and normalized:
/// position (x and y, in units of rho) and heading. Negative: not computed.
struct DubinsDefectMax {
  double position = -1.0;  ///< max |c_x|, |c_y| over the intervals (normalized)
  double heading = -1.0;   ///< max |c_theta| over the intervals
};

/// The larger of m and v, NaN never taken: std::max's rule with m first, the order in which
/// the host's loop meets them (order-free over any set that holds no NaN).
GTO_HD_INLINE double dubinsDefectMaxOf(double m, double v) { return m < v ? v : m; }

/// Interval j's local variables in double from final knots a, b in T and its length hj in T.
template <typename T>
GTO_HD_INLINE Vector<double, kDubinsLocalVars> dubinsDoubleInterval(const Vector<T, 4>& a, const Vector<T, 4>& b,
                                                                     T hj) {
  Vector<double, kDubinsLocalVars> z;
  GTO_UNROLL
  for (int i = 0; i < 4; ++i) {
    z[i] = double(a[i]);
    z[4 + i] = double(b[i]);
  }
  z[8] = double(hj);
  return z;
}

/// Interval z's defects in double from the sine and cosine of its first knot's heading (s0,
/// c0), which a walk along the knots takes from the interval before; returns the second
/// knot's in s1, c1.
GTO_HD_INLINE Vector<double, kDubinsDefects> dubinsDoubleDefects(const Vector<double, kDubinsLocalVars>& z, double s0,
                                                                 double c0, double* s1, double* c1) {
  double sm, cm;
  gto::sincos(z[6], s1, c1);
  gto::sincos(dubinsMidHeading(z), &sm, &cm);
  return dubinsDefectsFrom(z, s0, c0, *s1, *c1, sm, cm);
}

/// Both maxima of a and b (dubinsDefectMaxOf of each).
GTO_HD_INLINE DubinsDefectMax dubinsDefectMerge(const DubinsDefectMax& a, const DubinsDefectMax& b) {
  DubinsDefectMax m;
  m.position = dubinsDefectMaxOf(a.position, b.position);
  m.heading = dubinsDefectMaxOf(a.heading, b.heading);
  return m;
}

/// Lane `lane` of `lanes`' share of the defect maxima of a solution (knots w, interval length
/// h, interval scales or null): intervals lane, lane + lanes, ..., from 0. The kernel's warp
/// merges its 32 lanes' shares by shuffles; the maxima of all lanes' shares, in any order,
/// are those of the host's walk along the knots.
template <typename T>
GTO_HD_INLINE DubinsDefectMax dubinsLaneDefects(const Vector<T, 4>* w, int n, T h, const T* scale, int lane,
                                                int lanes) {
  DubinsDefectMax d;
  d.position = d.heading = 0.0;
  for (int j = lane; j < n; j += lanes) {
    const T hj = scale != nullptr ? scale[j] * h : h;
    const Vector<double, kDubinsLocalVars> z = dubinsDoubleInterval(w[j], w[j + 1], hj);
    double s0, c0, s1, c1;
    gto::sincos(z[2], &s0, &c0);
    const Vector<double, kDubinsDefects> c = dubinsDoubleDefects(z, s0, c0, &s1, &c1);
    // fabs on either side: std::abs(double) on the host is the same function.
    d.position = dubinsDefectMaxOf(dubinsDefectMaxOf(d.position, fabs(c[0])), fabs(c[1]));
    d.heading = dubinsDefectMaxOf(d.heading, fabs(c[2]));
  }
  return d;
}

}  // namespace gto
