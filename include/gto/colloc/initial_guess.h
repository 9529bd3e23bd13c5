/// @file
/// Initial guesses for the Dubins transcription, built from the pair alone: a direct
/// interpolation and heading programs of turn-straight-turn and turn-turn-turn shape.
/// None of them solves the Dubins problem; the analytic path is a separate, optional
/// warm start (colloc/dubins_solver.h).
///
/// A heading program is up to three segments at full turn rate (or straight) whose turn
/// angles come from the bearing to the goal; the pose is integrated exactly along it and
/// the remaining end-point error is spread linearly over time, so the guess meets start
/// and goal exactly but the dynamics only approximately. The program fixes which branch
/// theta_goal + 2 pi k the heading ends on, which is what decides the local optimum.
#pragma once

#include <cmath>

#include "gto/colloc/dubins_interval.h"
#include "gto/colloc/edge.h"
#include "gto/config.h"
#include "gto/linalg/core.h"
#include "gto/linalg/sincos.h"
#include "gto/models/dubins_path.h"

namespace gto {

/// Grid of the CCC shape search: middle-arc lengths in (pi, 2 pi) and first-arc splits.
constexpr int kCccGridB = 12;
/// Splits of the outer arcs tried per middle-arc length.
constexpr int kCccGridA = 16;

/// The multi-start patterns, in the order SolveOptions::starts takes them.
enum class GuessPattern : int {
  kDirect = 0,  ///< straight-line positions, heading linear on the nearest branch
  kLSL,         ///< left turn to the bearing, straight, left turn to the goal heading
  kRSR,         ///< right, straight, right
  kLSR,         ///< left, straight, right
  kRSL,         ///< right, straight, left
  kLRL,         ///< left, right (more than half a loop), left
  kRLR,         ///< right, left, right
};

/// A heading program: segment k turns turn[k] (+1 left, -1 right, 0 straight) for len[k].
template <typename T>
struct HeadingProgram {
  int turn[3] = {0, 0, 0};           ///< turn direction per segment
  T len[3] = {T(0), T(0), T(0)};     ///< segment lengths (normalized: radius 1)
  /// Total length (= duration at unit speed).
  GTO_HD_INLINE T total() const { return len[0] + len[1] + len[2]; }
};

namespace detail {

/// Pose after arclength s along a heading program from (0, 0, th0), unit radius.
template <typename T>
GTO_HD_INLINE void programPose(const HeadingProgram<T>& p, T th0, T s, T* x, T* y, T* th, int* seg) {
  T px = T(0), py = T(0), a = th0;
  T rest = s;
  *seg = 0;
  for (int k = 0; k < 3; ++k) {
    const T l = rest < p.len[k] ? (rest > T(0) ? rest : T(0)) : p.len[k];
    if (rest > T(0)) *seg = k;
    rest -= l;
    T s0, c0;
    gto::sincos(a, &s0, &c0);
    if (p.turn[k] == 0) {
      px += l * c0;
      py += l * s0;
    } else {
      const T sg = T(p.turn[k]);
      T s1, c1;
      gto::sincos(a + sg * l, &s1, &c1);
      px += sg * (s1 - s0);
      py -= sg * (c1 - c0);
      a += sg * l;
    }
  }
  *x = px;
  *y = py;
  *th = a;
}

/// Displacement of a unit-radius arc from heading a, turning sg (+-1) by l.
template <typename T>
GTO_HD_INLINE void arcDisplacement(T a, int sg, T l, T* dx, T* dy) {
  T s0, c0, s1, c1;
  gto::sincos(a, &s0, &c0);
  gto::sincos(a + T(sg) * l, &s1, &c1);
  *dx = T(sg) * (s1 - s0);
  *dy = -T(sg) * (c1 - c0);
}

}  // namespace detail

/// The heading program of a pattern for the normalized pair (start at the origin with
/// heading th0, goal (gx, gy, thg)); kDirect has none (returns false).
template <typename T>
GTO_HD bool guessProgram(GuessPattern p, T th0, T gx, T gy, T thg, HeadingProgram<T>* out) {
  using detail::mod2pi;
  const T pi = T(3.14159265358979323846);
  const T d = std::sqrt(gx * gx + gy * gy);
  const T bearing = d > T(1e-6) ? std::atan2(gy, gx) : th0;
  HeadingProgram<T> prog;
  switch (p) {
    case GuessPattern::kDirect: return false;
    case GuessPattern::kLSL:
    case GuessPattern::kRSR:
    case GuessPattern::kLSR:
    case GuessPattern::kRSL: {
      const int s1 = (p == GuessPattern::kLSL || p == GuessPattern::kLSR) ? 1 : -1;
      const int s3 = (p == GuessPattern::kLSL || p == GuessPattern::kRSL) ? 1 : -1;
      prog.turn[0] = s1;
      prog.turn[2] = s3;
      prog.len[0] = mod2pi(T(s1) * (bearing - th0));
      prog.len[2] = mod2pi(T(s3) * (thg - bearing));
      // Straight part: what is left of the goal vector along the bearing after both arcs.
      T ax, ay, bx, by;
      detail::arcDisplacement(th0, s1, prog.len[0], &ax, &ay);
      detail::arcDisplacement(bearing, s3, prog.len[2], &bx, &by);
      T sb, cb;
      gto::sincos(bearing, &sb, &cb);
      const T rest = (gx - ax - bx) * cb + (gy - ay - by) * sb;
      prog.len[1] = rest > T(0) ? rest : T(0);
      break;
    }
    case GuessPattern::kLRL:
    case GuessPattern::kRLR: {
      const int s1 = p == GuessPattern::kLRL ? 1 : -1;
      // a - b + c = the heading change in the s1 sense (mod 2 pi). The middle arc is the
      // long one, as in the CCC words. The split is picked on a coarse grid by the
      // end-point miss of the integrated program: a shape search, not the closed form.
      const T delta = mod2pi(T(s1) * (thg - th0));
      prog.turn[0] = s1;
      prog.turn[1] = -s1;
      prog.turn[2] = s1;
      // Both heading branches: a + c = delta + b, or delta + b - 2 pi (one loop less).
      // The score adds a little length so that a full extra loop (which ends near the
      // same point) loses to the path without it.
      T bestScore = T(-1);
      HeadingProgram<T> best = prog;
      for (int branch = 0; branch < 2; ++branch) {
        for (int ib = 0; ib < kCccGridB; ++ib) {
          const T b = pi * (T(1) + T(ib + 1) / T(kCccGridB + 1));
          const T outer = delta + b - (branch == 1 ? T(2) * pi : T(0));
          if (outer < T(0)) continue;
          for (int ia = 0; ia <= kCccGridA; ++ia) {
            HeadingProgram<T> cand = prog;
            cand.len[0] = outer * T(ia) / T(kCccGridA);
            cand.len[1] = b;
            cand.len[2] = outer - cand.len[0];
            T ex, ey, eth;
            int seg;
            detail::programPose(cand, th0, cand.total(), &ex, &ey, &eth, &seg);
            const T score = std::sqrt((ex - gx) * (ex - gx) + (ey - gy) * (ey - gy)) + T(0.05) * cand.total();
            if (bestScore < T(0) || score < bestScore) {
              bestScore = score;
              best = cand;
            }
          }
        }
      }
      prog = best;
      break;
    }
  }
  *out = prog;
  return true;
}

/// Fills knots w[0..n] = (x, y, theta, u) and the mean interval length h of pattern p for
/// the normalized pair; the heading ends on the branch the pattern implies. |u| <= uMax.
/// Knot i sits at time fraction knotFrac[i] (0 .. 1, increasing), or i / n if null.
template <typename T>
GTO_HD void guessKnots(GuessPattern p, int n, T th0, T gx, T gy, T thg, T uMax, Vector<T, 4>* w, T* h,
                       const T* knotFrac = nullptr) {
  const T twoPi = T(6.283185307179586476925286766559);
  HeadingProgram<T> prog;
  if (!guessProgram(p, th0, gx, gy, thg, &prog)) {
    // Direct: one constant-rate turn through the heading change on the nearest branch,
    // long enough for the distance and the turn-rate bound; integrated exactly, then the
    // end-point miss is spread over time like the programs'.
    T delta = thg - th0;
    delta -= twoPi * std::floor(delta / twoPi + T(0.5));
    const T d = std::sqrt(gx * gx + gy * gy);
    const T absDelta = delta < T(0) ? -delta : delta;
    T tf = (d > absDelta / uMax ? d : absDelta / uMax) * T(1.05);
    tf = tf > T(1e-3) ? tf : T(1e-3);
    const T omega = delta / tf;
    auto pose = [&](T t, T* x, T* y) {
      T s0, c0, s1, c1;
      gto::sincos(th0, &s0, &c0);
      gto::sincos(th0 + omega * t, &s1, &c1);
      if (omega * tf > T(1e-4) || omega * tf < T(-1e-4)) {
        *x = (s1 - s0) / omega;
        *y = -(c1 - c0) / omega;
      } else {
        *x = t * c0;
        *y = t * s0;
      }
    };
    T ex, ey;
    pose(tf, &ex, &ey);
    for (int i = 0; i <= n; ++i) {
      const T s = knotFrac != nullptr ? knotFrac[i] : T(i) / T(n);
      T x, y;
      pose(s * tf, &x, &y);
      w[i] = Vector<T, 4>(x + s * (gx - ex), y + s * (gy - ey), th0 + s * delta, omega);
    }
    *h = tf / T(n);
    return;
  }
  T tf = prog.total();
  tf = tf > T(1e-3) ? tf : T(1e-3);
  T ex, ey, eth;
  int seg;
  detail::programPose(prog, th0, tf, &ex, &ey, &eth, &seg);
  const T branch = thg + twoPi * std::floor((eth - thg) / twoPi + T(0.5));
  for (int i = 0; i <= n; ++i) {
    const T s = knotFrac != nullptr ? knotFrac[i] : T(i) / T(n);
    T x, y, th;
    detail::programPose(prog, th0, s * tf, &x, &y, &th, &seg);
    w[i] = Vector<T, 4>(x + s * (gx - ex), y + s * (gy - ey), th + s * (branch - eth),
                        uMax * T(prog.turn[seg]));
  }
  *h = tf / T(n);
}

}  // namespace gto
