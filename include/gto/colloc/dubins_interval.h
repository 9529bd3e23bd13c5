/// @file
/// One collocation interval of the Dubins car: midpoint defects, their Jacobian and the
/// Hessian of a multiplier-weighted sum, written once for the CPU backends and the kernel.
///
/// Units are normalized (speed 1, turning radius 1, so |u| <= 1; see colloc/problem.h).
/// Interval j joins knots w_j = (x, y, theta, u) and w_{j+1}; h is its duration. Position
/// is a cubic Hermite spline whose end slopes are the dynamics (cos theta, sin theta) at
/// the knots; the turn rate is linear and the heading its exact integral (quadratic, so
/// theta' = u everywhere). The defects are those of the dynamics at the midpoint s = 1/2,
/// multiplied by h so that they stay bounded as h -> 0:
///   c_x = 3/2 (x1 - x0) - h/4 (cos th0 + cos th1) - h cos thm
///   c_y = 3/2 (y1 - y0) - h/4 (sin th0 + sin th1) - h sin thm
///   c_t = (th1 - th0) - h/2 (u0 + u1),   thm = (th0 + th1)/2 + h (u0 - u1)/8.
/// (p'(1/2) of the Hermite cubic is 3/2 (p1 - p0) / h - (f0 + f1) / 4.)
/// Why not the seed's piecewise-linear heading (thm = (th0 + th1)/2): then the N + 1 knot
/// rates enter only through N interval means, which leaves a free alternating mode in u
/// that a bang-bang switch between knots excites (measured: +-0.5 rad/s oscillations along
/// straight segments and RK4 end misses of 1.6e-3 x length at N = 64).
#pragma once

#include <cmath>

#include "gto/config.h"
#include "gto/linalg/core.h"
#include "gto/linalg/sincos.h"

namespace gto {

/// Local variables of an interval: z = (x0, y0, th0, u0, x1, y1, th1, u1, h).
constexpr int kDubinsLocalVars = 9;
/// Knot variables (x, y, theta, u).
constexpr int kDubinsKnotVars = 4;
/// Defects per interval.
constexpr int kDubinsDefects = 3;

/// Defects, Jacobian and weighted Hessian of one interval at one point.
template <typename T>
struct DubinsIntervalEval {
  Vector<T, kDubinsDefects> c;                         ///< defects (c_x, c_y, c_t)
  Matrix<T, kDubinsDefects, kDubinsLocalVars> jac;     ///< dc/dz
  Matrix<T, kDubinsLocalVars, kDubinsLocalVars> hess;  ///< sum_i lambda_i d2c_i/dz2 (if asked)
};

/// Midpoint heading of interval z: that of the integrated linear turn rate, written symmetrically.
template <typename T>
GTO_HD_INLINE T dubinsMidHeading(const Vector<T, kDubinsLocalVars>& z) {
  return T(0.5) * (z.template ve<2>() + z.template ve<6>()) +
         T(0.125) * z.template ve<8>() * (z.template ve<3>() - z.template ve<7>());
}

/// Defects of interval z from the sines and cosines of its knot headings (s0, c0; s1, c1) and of
/// its midpoint heading (sm, cm): a caller that walks the knots takes each knot's once.
template <typename T>
GTO_HD_INLINE Vector<T, kDubinsDefects> dubinsDefectsFrom(const Vector<T, kDubinsLocalVars>& z, T s0, T c0, T s1,
                                                          T c1, T sm, T cm) {
  const T h = z.template ve<8>();
  const T q = T(0.25) * h, hh = T(0.5) * h;
  Vector<T, kDubinsDefects> c;
  c.template ve<0>() = T(1.5) * (z.template ve<4>() - z.template ve<0>()) - q * (c0 + c1) - h * cm;
  c.template ve<1>() = T(1.5) * (z.template ve<5>() - z.template ve<1>()) - q * (s0 + s1) - h * sm;
  c.template ve<2>() = (z.template ve<6>() - z.template ve<2>()) - hh * (z.template ve<3>() + z.template ve<7>());
  return c;
}

/// Evaluates interval defects at z; with lambda given, also the Hessian of lambda^T c.
/// Jacobian and Hessian are exact (checked against finite differences in the tests).
template <typename T>
GTO_HD_INLINE void dubinsInterval(const Vector<T, kDubinsLocalVars>& z,
                                  const Vector<T, kDubinsDefects>* lambda,
                                  DubinsIntervalEval<T>& out) {
  const T th0 = z.template ve<2>(), u0 = z.template ve<3>();
  const T th1 = z.template ve<6>(), u1 = z.template ve<7>();
  const T h = z.template ve<8>();
  const T thm = dubinsMidHeading(z);
  T s0, c0, s1, c1, sm, cm;
  gto::sincos(th0, &s0, &c0);
  gto::sincos(th1, &s1, &c1);
  gto::sincos(thm, &sm, &cm);
  const T q = T(0.25) * h, hh = T(0.5) * h;
  out.c = dubinsDefectsFrom(z, s0, c0, s1, c1, sm, cm);

  // Gradient of thm: d/dth0 = d/dth1 = 1/2, d/du0 = h/8, d/du1 = -h/8, d/dh = (u0 - u1)/8.
  const T gu = T(0.125) * h, gh = T(0.125) * (u0 - u1);
  out.jac = Matrix<T, kDubinsDefects, kDubinsLocalVars>::zero();
  auto& J = out.jac;
  // c_x = 3/2 dx - h/4 (cos th0 + cos th1) - h cos thm
  J.template me<0, 0>() = T(-1.5);
  J.template me<0, 4>() = T(1.5);
  J.template me<0, 2>() = q * s0 + hh * sm;
  J.template me<0, 6>() = q * s1 + hh * sm;
  J.template me<0, 3>() = h * sm * gu;
  J.template me<0, 7>() = -h * sm * gu;
  J.template me<0, 8>() = T(-0.25) * (c0 + c1) - cm + h * sm * gh;
  // c_y = 3/2 dy - h/4 (sin th0 + sin th1) - h sin thm
  J.template me<1, 1>() = T(-1.5);
  J.template me<1, 5>() = T(1.5);
  J.template me<1, 2>() = -q * c0 - hh * cm;
  J.template me<1, 6>() = -q * c1 - hh * cm;
  J.template me<1, 3>() = -h * cm * gu;
  J.template me<1, 7>() = h * cm * gu;
  J.template me<1, 8>() = T(-0.25) * (s0 + s1) - sm - h * cm * gh;
  // c_t = (th1 - th0) - h/2 (u0 + u1)
  J.template me<2, 2>() = T(-1);
  J.template me<2, 6>() = T(1);
  J.template me<2, 3>() = -hh;
  J.template me<2, 7>() = -hh;
  J.template me<2, 8>() = T(-0.5) * (u0 + u1);

  out.hess = Matrix<T, kDubinsLocalVars, kDubinsLocalVars>::zero();
  if (lambda == nullptr) return;
  const T lx = lambda->template ve<0>(), ly = lambda->template ve<1>(), lt = lambda->template ve<2>();
  auto& H = out.hess;
  // Knot terms -h/4 (lx cos th_k + ly sin th_k), k = 0, 1: second derivatives in (th_k, h).
  H.template me<2, 2>() = q * (lx * c0 + ly * s0);
  H.template me<6, 6>() = q * (lx * c1 + ly * s1);
  H.template me<2, 8>() = T(0.25) * (lx * s0 - ly * c0);
  H.template me<6, 8>() = T(0.25) * (lx * s1 - ly * c1);
  // Midpoint term m = -h (lx cos thm + ly sin thm) = -h a(thm), with a' = b, a'' = -a:
  //   a = lx cos + ly sin, b = -lx sin + ly cos. Hessian of m:
  //   -(grad h grad thm^T + grad thm grad h^T) b + h a grad thm grad thm^T - h b Hess(thm),
  //   Hess(thm) nonzero only at (u0, h) = 1/8 and (u1, h) = -1/8.
  const T a = lx * cm + ly * sm, b = -lx * sm + ly * cm;
  const T gthm[kDubinsLocalVars] = {T(0), T(0), T(0.5), gu, T(0), T(0), T(0.5), -gu, gh};
  GTO_UNROLL
  for (int i = 0; i < kDubinsLocalVars; ++i) {
    GTO_UNROLL
    for (int k = 0; k < kDubinsLocalVars; ++k) {
      T v = h * a * gthm[i] * gthm[k];
      if (i == 8) v -= b * gthm[k];
      if (k == 8) v -= b * gthm[i];
      H(i, k) += v;
    }
  }
  H.template me<3, 8>() -= h * b * T(0.125);
  H.template me<8, 3>() -= h * b * T(0.125);
  H.template me<7, 8>() += h * b * T(0.125);
  H.template me<8, 7>() += h * b * T(0.125);
  // c_t: -h/2 (u0 + u1).
  H.template me<3, 8>() -= T(0.5) * lt;
  H.template me<8, 3>() -= T(0.5) * lt;
  H.template me<7, 8>() -= T(0.5) * lt;
  H.template me<8, 7>() -= T(0.5) * lt;
  // Symmetric knot/h entries set above only on one side.
  H.template me<8, 2>() = H.template me<2, 8>();
  H.template me<8, 6>() = H.template me<6, 8>();
}

/// The 13 entries of an interval's defect Jacobian that depend on the point (the (th, u, h)
/// columns of c_x and c_y, the (u, h) columns of c_t); the other 14 are the constants and
/// zeros dubinsInterval writes. Storing only these saves 56 of 108 bytes an interval in
/// float, where the workspace lives in shared memory and decides how many edges fit on an SM.
template <typename T>
struct DubinsJacobianVarying {
  static constexpr int kCount = 13;  ///< stored entries
  T v[kCount];                       ///< row 0: cols 2 3 6 7 8; row 1: the same; row 2: 3 7 8

  /// Row of stored entry i.
  GTO_HD_INLINE static constexpr int rowOf(int i) { return i < 5 ? 0 : (i < 10 ? 1 : 2); }
  /// Column of stored entry i: (2 3 6 7 8) in rows 0 and 1, (3 7 8) in row 2.
  GTO_HD_INLINE static constexpr int colOf(int i) {
    return i < 10 ? (i % 5 < 2 ? 2 + i % 5 : 4 + i % 5) : (i == 10 ? 3 : (i == 11 ? 7 : 8));
  }

  /// Keeps the varying entries of j (which must have dubinsInterval's constant entries).
  GTO_HD_INLINE static DubinsJacobianVarying pack(const Matrix<T, kDubinsDefects, kDubinsLocalVars>& j) {
    DubinsJacobianVarying p;
    GTO_UNROLL
    for (int i = 0; i < kCount; ++i) p.v[i] = j(rowOf(i), colOf(i));
    return p;
  }

  /// The whole Jacobian, constants restored exactly as dubinsInterval writes them.
  GTO_HD_INLINE Matrix<T, kDubinsDefects, kDubinsLocalVars> full() const {
    Matrix<T, kDubinsDefects, kDubinsLocalVars> j = Matrix<T, kDubinsDefects, kDubinsLocalVars>::zero();
    j.template me<0, 0>() = T(-1.5);
    j.template me<0, 4>() = T(1.5);
    j.template me<1, 1>() = T(-1.5);
    j.template me<1, 5>() = T(1.5);
    j.template me<2, 2>() = T(-1);
    j.template me<2, 6>() = T(1);
    GTO_UNROLL
    for (int i = 0; i < kCount; ++i) j(rowOf(i), colOf(i)) = v[i];
    return j;
  }
};

/// Smoothing length of the chord cost, sqrt(|dp|^2 + eps^2): keeps it twice differentiable
/// where two knots coincide (normalized units).
constexpr double kDubinsChordEps = 1e-6;

/// One interval's share of the objective with its gradient and Hessian (local vars z).
template <typename T>
struct DubinsCostEval {
  T f;                                           ///< value
  Vector<T, kDubinsLocalVars> grad;              ///< df/dz
  Matrix<T, kDubinsLocalVars, kDubinsLocalVars> hess;  ///< d2f/dz2 (if asked)
};

/// Interval cost: path length h (the objective N h = t_f in normalized units), or the
/// seed's chord length |p1 - p0| (its Eq. 14, smoothed by kDubinsChordEps).
template <typename T>
GTO_HD_INLINE void dubinsIntervalCost(bool chord, const Vector<T, kDubinsLocalVars>& z, bool withHessian,
                                      DubinsCostEval<T>& out) {
  out.grad = Vector<T, kDubinsLocalVars>::zero();
  if (withHessian) out.hess = Matrix<T, kDubinsLocalVars, kDubinsLocalVars>::zero();
  if (!chord) {
    out.f = z.template ve<8>();
    out.grad.template ve<8>() = T(1);
    return;
  }
  const T dx = z.template ve<4>() - z.template ve<0>(), dy = z.template ve<5>() - z.template ve<1>();
  const T eps = T(kDubinsChordEps);
  const T r2 = dx * dx + dy * dy + eps * eps;
  const T r = gto::sqrt(r2);
  out.f = r;
  out.grad.template ve<0>() = -dx / r;
  out.grad.template ve<1>() = -dy / r;
  out.grad.template ve<4>() = dx / r;
  out.grad.template ve<5>() = dy / r;
  if (!withHessian) return;
  // (I - n n^T) / r on the difference p1 - p0: +M on both knots, -M between them.
  const T r3 = r2 * r;
  const T m[2][2] = {{(r2 - dx * dx) / r3, -dx * dy / r3}, {-dx * dy / r3, (r2 - dy * dy) / r3}};
  GTO_UNROLL
  for (int a = 0; a < 2; ++a) {
    GTO_UNROLL
    for (int b = 0; b < 2; ++b) {
      out.hess(a, b) = m[a][b];
      out.hess(4 + a, 4 + b) = m[a][b];
      out.hess(a, 4 + b) = -m[a][b];
      out.hess(4 + a, b) = -m[a][b];
    }
  }
}

/// Heading of the interval at s in [0, 1]: interpolates both knots, slope u0 at s = 0 and
/// u1 at s = 1 (in time), the midpoint heading of the defects at s = 1/2.
template <typename T>
GTO_HD_INLINE T dubinsIntervalHeading(const Vector<T, kDubinsLocalVars>& z, T s) {
  return (T(1) - s) * z.template ve<2>() + s * z.template ve<6>() +
         T(0.5) * z.template ve<8>() * s * (T(1) - s) * (z.template ve<3>() - z.template ve<7>());
}

/// Position of the interval's Hermite cubic at s in [0, 1] (normalized units).
template <typename T>
GTO_HD_INLINE void dubinsIntervalPosition(const Vector<T, kDubinsLocalVars>& z, T s, T* x, T* y) {
  const T h = z.template ve<8>();
  T s0, c0, s1, c1;
  gto::sincos(z.template ve<2>(), &s0, &c0);
  gto::sincos(z.template ve<6>(), &s1, &c1);
  const T s2 = s * s, s3 = s2 * s;
  const T h00 = T(2) * s3 - T(3) * s2 + T(1), h10 = s3 - T(2) * s2 + s;
  const T h01 = T(-2) * s3 + T(3) * s2, h11 = s3 - s2;
  *x = h00 * z.template ve<0>() + h10 * h * c0 + h01 * z.template ve<4>() + h11 * h * c1;
  *y = h00 * z.template ve<1>() + h10 * h * s0 + h01 * z.template ve<5>() + h11 * h * s1;
}

}  // namespace gto
