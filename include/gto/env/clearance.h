/// @file
/// Dense, certified clearance of a trajectory against a forest.
///
/// The per-sample and per-interval math is written once as GTO_HD templates on flat
/// arrays, so that a CUDA kernel (one thread per interval) runs the same code as the host
/// check below; the host adds the forest's grid as the clearance query.
///
/// Why the result is a certified lower bound and not just a sampled minimum: on an
/// interval of duration h the Hermite position is the cubic Bezier curve with control
/// points b0 = p0, b1 = p0 + h v (cos th0, sin th0) / 3, b2 = p1 - h v (cos th1, sin th1) / 3,
/// b3 = p1. Its derivative is a quadratic Bezier with control points 3 (b_{i+1} - b_i), and
/// a Bezier curve lies in the convex hull of its control points, so the speed satisfies
/// |p'(t)| <= L = 3 max_i |b_{i+1} - b_i| / h. The clearance c is 1-Lipschitz in the position
/// (a minimum of distance functions), so c(p(t)) is L-Lipschitz in time. With samples
/// t_k spaced delta apart, for t in [t_k, t_{k+1}]:
///   c(p(t)) >= max(c_k - L (t - t_k), c_{k+1} - L (t_{k+1} - t)) >= (c_k + c_{k+1} - L delta) / 2,
/// which is at least min(c_k, c_{k+1}) - L delta / 2. The minimum of these pair bounds over
/// all sample pairs is a lower bound on the true minimum along the spline, and it is at most
/// L delta / 2 below the smallest sample (the "slack").
#pragma once

#include <cstdint>

#include "gto/colloc/edge.h"
#include "gto/config.h"
#include "gto/env/forest.h"
#include "gto/linalg/scalar_math.h"
#include "gto/linalg/sincos.h"

namespace gto::env {

/// Signed distance [m] from (x, y) to the surface of the disc (cx, cy, r): negative inside.
template <typename T>
GTO_HD_INLINE T circleSurfaceDistance(T cx, T cy, T r, T x, T y) {
  const T dx = x - cx, dy = y - cy;
  return gto::sqrt(dx * dx + dy * dy) - r;
}

/// Signed distance [m] from (x, y) to the outside of the rectangle: inside, the distance to
/// the nearest edge (> 0); outside, minus the distance to the rectangle.
template <typename T>
GTO_HD_INLINE T rectClearance(T xmin, T ymin, T xmax, T ymax, T x, T y) {
  const T dx = gto::max(xmin - x, x - xmax);  // > 0: outside in x, by dx
  const T dy = gto::max(ymin - y, y - ymax);
  if (dx <= T(0) && dy <= T(0)) return -gto::max(dx, dy);
  const T ox = gto::max(dx, T(0)), oy = gto::max(dy, T(0));
  return -gto::sqrt(ox * ox + oy * oy);
}

/// Smallest surface distance [m] from (x, y) over count discs (tx[i], ty[i], tr[i]), brute
/// force, and at most upper (pass the rectangle's clearance, or a large value).
template <typename T>
GTO_HD T circleClearance(const T* tx, const T* ty, const T* tr, int count, T x, T y, T upper) {
  T best = upper;
  for (int i = 0; i < count; ++i) best = gto::min(best, circleSurfaceDistance(tx[i], ty[i], tr[i], x, y));
  return best;
}

/// Brute-force forest clearance [m]: rectangle bounds[0..3] = (xmin, ymin, xmax, ymax) and
/// count discs; the same value as Forest2D::clearance (which adds a grid).
template <typename T>
GTO_HD T forestClearance(const T* bounds, const T* tx, const T* ty, const T* tr, int count, T x, T y) {
  return circleClearance(tx, ty, tr, count, x, y, rectClearance(bounds[0], bounds[1], bounds[2], bounds[3], x, y));
}

/// Bezier control points bx[0..3], by[0..3] of one interval's Hermite position from the knot
/// positions and the cosines and sines of their headings; hv = duration [s] * speed [m/s].
template <typename T>
GTO_HD_INLINE void hermiteBezierCS(T x0, T y0, T c0, T s0, T x1, T y1, T c1, T s1, T hv, T* bx, T* by) {
  const T k = hv / T(3);
  bx[0] = x0;
  by[0] = y0;
  bx[1] = x0 + k * c0;
  by[1] = y0 + k * s0;
  bx[2] = x1 - k * c1;
  by[2] = y1 - k * s1;
  bx[3] = x1;
  by[3] = y1;
}

/// hermiteBezierCS from knots (x0, y0, th0) and (x1, y1, th1), headings within gto::sincos's
/// accurate range (|th| <= 1e6 double, 8192 float; the host check uses std::cos instead).
template <typename T>
GTO_HD_INLINE void hermiteBezier(T x0, T y0, T th0, T x1, T y1, T th1, T hv, T* bx, T* by) {
  T s0, c0, s1, c1;
  gto::sincos(th0, &s0, &c0);
  gto::sincos(th1, &s1, &c1);
  hermiteBezierCS(x0, y0, c0, s0, x1, y1, c1, s1, hv, bx, by);
}

/// Bound on the speed |dp/dt| [m/s] over an interval of duration h [s]: 3 max|b_{i+1} - b_i| / h.
template <typename T>
GTO_HD_INLINE T bezierSpeedBound(const T* bx, const T* by, T h) {
  T m = T(0);
  for (int i = 0; i < 3; ++i) {
    const T dx = bx[i + 1] - bx[i], dy = by[i + 1] - by[i];
    m = gto::max(m, dx * dx + dy * dy);
  }
  return T(3) * gto::sqrt(m) / h;
}

/// Point of the cubic Bezier curve at parameter s in [0, 1] (Bernstein form).
template <typename T>
GTO_HD_INLINE void bezierPoint(const T* bx, const T* by, T s, T* x, T* y) {
  const T r = T(1) - s;
  const T w0 = r * r * r, w1 = T(3) * r * r * s, w2 = T(3) * r * s * s, w3 = s * s * s;
  *x = w0 * bx[0] + w1 * bx[1] + w2 * bx[2] + w3 * bx[3];
  *y = w0 * by[0] + w1 * by[1] + w2 * by[2] + w3 * by[3];
}

/// Largest number of sub-intervals one interval is cut into; beyond it the spacing (and so
/// the slack) grows instead of the work, and the bound stays valid.
constexpr int kMaxIntervalSubdivisions = 1 << 16;

/// Sub-intervals m for one interval: the fewest with L h / m <= maxStep [m], 1..kMaxIntervalSubdivisions.
template <typename T>
GTO_HD_INLINE int intervalSubdivisions(T speedBound, T h, T maxStep) {
  const T r = speedBound * h / maxStep;
  if (!(r > T(1))) return 1;  // also catches NaN
  if (r >= T(kMaxIntervalSubdivisions)) return kMaxIntervalSubdivisions;
  const int m = static_cast<int>(r);  // floor, as r > 0
  return T(m) < r ? m + 1 : m;
}

/// Result of one interval's check.
template <typename T>
struct IntervalClearance {
  T bound;      ///< certified lower bound on the clearance along the interval [m]
  T minSample;  ///< smallest sampled clearance [m]
  T sMin;       ///< parameter in [0, 1] of that sample
  T slack;      ///< L delta / 2: bound >= minSample - slack [m]
};

/// Certified check of one interval: m + 1 equally spaced samples of clear(x, y) along the
/// Bezier curve, pair bounds (c_k + c_{k+1} - L delta) / 2 (see the file comment).
/// clear is any 1-Lipschitz clearance, e.g. forestClearance; h [s] > 0, m >= 1.
template <typename T, typename ClearFn>
GTO_HD IntervalClearance<T> intervalClearance(const T* bx, const T* by, T h, int m, const ClearFn& clear) {
  const T speed = bezierSpeedBound(bx, by, h);
  const T lipDelta = speed * h / T(m);  // L delta: the most the clearance changes between samples
  IntervalClearance<T> out;
  out.slack = lipDelta / T(2);
  T x, y;
  bezierPoint(bx, by, T(0), &x, &y);
  T prev = clear(x, y);
  out.minSample = prev;
  out.sMin = T(0);
  out.bound = prev;
  for (int k = 1; k <= m; ++k) {
    const T s = T(k) / T(m);
    bezierPoint(bx, by, s, &x, &y);
    const T c = clear(x, y);
    if (c < out.minSample) {
      out.minSample = c;
      out.sMin = s;
    }
    // The pair bound; by the Lipschitz bound it is <= min(prev, c), the min only guards rounding.
    const T pair = gto::min((prev + c - lipDelta) / T(2), gto::min(prev, c));
    out.bound = gto::min(out.bound, pair);
    prev = c;
  }
  return out;
}

/// Result of a dense trajectory check.
struct ClearanceReport {
  double minClearance = 0;     ///< certified lower bound on the clearance along the spline [m]
  double timeOfMin = 0;        ///< time [s] of the sample with the smallest clearance
  bool collisionFree = false;  ///< minClearance >= margin
  std::int64_t samples = 0;    ///< clearance evaluations made
  double slack = 0;            ///< largest L delta / 2: the true minimum is <= minClearance + slack [m]
};

/// Default largest distance bound between samples [m] when maxStep = 0: slack <= 1 cm.
constexpr double kDefaultClearanceStep = 0.02;

/// Throws the std::invalid_argument trajectoryClearance throws for these arguments (see
/// there); returns if they are acceptable. The batch checkers validate with it.
void checkClearanceInput(const Trajectory& trajectory, double margin, double maxStep);

/// Certified lower bound on the clearance of the trajectory's position spline (Hermite, as
/// Trajectory::stateAt) in the forest, sampled so that L delta <= maxStep (0: the default).
/// Throws std::invalid_argument for an empty trajectory, times that are not increasing or
/// not one per knot, non-finite knots, speed <= 0, margin < 0 or maxStep < 0.
ClearanceReport trajectoryClearance(const Forest2D& forest, const Trajectory& trajectory, double margin = 0.0,
                                    double maxStep = 0.0);

}  // namespace gto::env
