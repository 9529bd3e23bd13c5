/// @file
/// Analytic shortest paths of the Dubins car (forward only, bounded turn rate), robust on
/// every input, for host and device: the planners' cheap lower bound, an optional warm start
/// for the collocation solver, and the steering of our OMPL baselines.
///
/// After L. E. Dubins (1957) and A. M. Shkel, V. J. Lumelsky, "Classification of the Dubins
/// set" (2001): the optimum is one of six words of at most three segments, each a left turn
/// (L), right turn (R) or straight (S), at the minimum turning radius. Unlike OMPL 1.5.2's
/// DubinsStateSpace, nothing here asserts on nearly degenerate pairs: every word is evaluated
/// with guarded square roots and arc cosines, and a word is kept only if it is feasible.
#pragma once

#include <cmath>
#include <cstdint>

#include "gto/config.h"
#include "gto/linalg/matrix.h"
#include "gto/linalg/sincos.h"

namespace gto {

/// The six Dubins words; segment k of a word turns left (+1), goes straight (0) or right (-1).
enum class DubinsWord : std::uint8_t { kLSL = 0, kLSR, kRSL, kRSR, kRLR, kLRL };

/// Number of Dubins words.
constexpr int kDubinsWordCount = 6;

/// Turn direction of segment k (0..2) of word w: +1 left, 0 straight, -1 right.
GTO_HD_INLINE int dubinsTurn(DubinsWord w, int k) {
  // Rows in DubinsWord order; kept as a switch so device code needs no table in memory.
  switch (w) {
    case DubinsWord::kLSL: return k == 1 ? 0 : 1;
    case DubinsWord::kLSR: return k == 0 ? 1 : (k == 1 ? 0 : -1);
    case DubinsWord::kRSL: return k == 0 ? -1 : (k == 1 ? 0 : 1);
    case DubinsWord::kRSR: return k == 1 ? 0 : -1;
    case DubinsWord::kRLR: return k == 1 ? 1 : -1;
    case DubinsWord::kLRL: return k == 1 ? -1 : 1;
  }
  return 0;
}

/// Printable name of a word ("LSL", ...).
inline const char* dubinsWordName(DubinsWord w) {
  constexpr const char* kNames[kDubinsWordCount] = {"LSL", "LSR", "RSL", "RSR", "RLR", "LRL"};
  return kNames[static_cast<int>(w)];
}

/// A Dubins path: word, segment lengths in units of the turning radius, and the radius.
/// valid is false for bad input (non-finite poses, radius <= 0); the lengths are then unset.
template <typename T>
struct DubinsPath {
  DubinsWord word = DubinsWord::kLSL;  ///< which of the six words
  T seg[3] = {T(0), T(0), T(0)};      ///< segment lengths / rho (turn angles for L and R), >= 0
  T rho = T(1);                        ///< minimum turning radius [m]
  bool valid = false;                  ///< false if the input was rejected

  /// Total length [m].
  GTO_HD_INLINE T length() const { return rho * (seg[0] + seg[1] + seg[2]); }
};

namespace detail {

/// Machine epsilon usable in device code without relaxed constexpr.
template <typename T>
GTO_HD_INLINE constexpr T epsilon() {
  return sizeof(T) == sizeof(float) ? T(1.1920928955078125e-7) : T(2.220446049250313e-16);
}

/// Angle wrapped to [0, 2 pi); values within a few ulps of 2 pi map to 0, since a full
/// loop is never part of a shortest path and roundoff must not add one.
template <typename T>
GTO_HD_INLINE T mod2pi(T a) {
  const T twoPi = T(6.283185307179586476925286766559);
  T r = a - twoPi * std::floor(a / twoPi);
  if (r < T(0)) r += twoPi;
  if (r >= twoPi - T(64) * epsilon<T>() * twoPi) r = T(0);
  return r;
}

/// Square root that treats a slightly negative argument (roundoff at a tangency) as zero;
/// returns -1 for a truly negative argument (the word does not exist).
template <typename T>
GTO_HD_INLINE T guardedSqrt(T x, T tol) {
  if (x >= T(0)) return std::sqrt(x);
  return x > -tol ? T(0) : T(-1);
}

}  // namespace detail

/// Segment lengths of word w for the normalized problem: start at the origin with heading
/// alpha, goal at (d, 0) with heading beta (d = distance / rho). Returns false if w does
/// not exist for this pair.
template <typename T>
GTO_HD bool dubinsWordSegments(DubinsWord w, T d, T alpha, T beta, T seg[3]) {
  using detail::mod2pi;
  const T tol = T(1024) * detail::epsilon<T>() * (T(4) + d * d);
  // gto::sincos keeps device code free of local memory (see sincos.h).
  T sa, ca, sb, cb, sab, cab;
  gto::sincos(alpha, &sa, &ca);
  gto::sincos(beta, &sb, &cb);
  gto::sincos(alpha - beta, &sab, &cab);
  const T twoPi = T(6.283185307179586476925286766559);
  switch (w) {
    case DubinsWord::kLSL: {
      const T p = detail::guardedSqrt(T(2) + d * d - T(2) * cab + T(2) * d * (sa - sb), tol);
      if (p < T(0)) return false;
      const T th = std::atan2(cb - ca, d + sa - sb);
      seg[0] = mod2pi(th - alpha);
      seg[1] = p;
      seg[2] = mod2pi(beta - th);
      return true;
    }
    case DubinsWord::kRSR: {
      const T p = detail::guardedSqrt(T(2) + d * d - T(2) * cab + T(2) * d * (sb - sa), tol);
      if (p < T(0)) return false;
      const T th = std::atan2(ca - cb, d - sa + sb);
      seg[0] = mod2pi(alpha - th);
      seg[1] = p;
      seg[2] = mod2pi(th - beta);
      return true;
    }
    case DubinsWord::kLSR: {
      const T p = detail::guardedSqrt(T(-2) + d * d + T(2) * cab + T(2) * d * (sa + sb), tol);
      if (p < T(0)) return false;
      const T th = std::atan2(-ca - cb, d + sa + sb) - std::atan2(T(-2), p);
      seg[0] = mod2pi(th - alpha);
      seg[1] = p;
      seg[2] = mod2pi(th - beta);
      return true;
    }
    case DubinsWord::kRSL: {
      const T p = detail::guardedSqrt(T(-2) + d * d + T(2) * cab - T(2) * d * (sa + sb), tol);
      if (p < T(0)) return false;
      const T th = std::atan2(ca + cb, d - sa - sb) - std::atan2(T(2), p);
      seg[0] = mod2pi(alpha - th);
      seg[1] = p;
      seg[2] = mod2pi(beta - th);
      return true;
    }
    case DubinsWord::kRLR: {
      T c = (T(6) - d * d + T(2) * cab + T(2) * d * (sa - sb)) / T(8);
      if (c > T(1) + tol || c < T(-1) - tol) return false;
      c = c > T(1) ? T(1) : (c < T(-1) ? T(-1) : c);
      const T p = mod2pi(twoPi - std::acos(c));
      seg[0] = mod2pi(alpha - std::atan2(ca - cb, d - sa + sb) + p / T(2));
      seg[1] = p;
      seg[2] = mod2pi(alpha - beta - seg[0] + p);
      return true;
    }
    case DubinsWord::kLRL: {
      T c = (T(6) - d * d + T(2) * cab + T(2) * d * (sb - sa)) / T(8);
      if (c > T(1) + tol || c < T(-1) - tol) return false;
      c = c > T(1) ? T(1) : (c < T(-1) ? T(-1) : c);
      const T p = mod2pi(twoPi - std::acos(c));
      seg[0] = mod2pi(-alpha - std::atan2(ca - cb, d + sa - sb) + p / T(2));
      seg[1] = p;
      seg[2] = mod2pi(beta - alpha - seg[0] + p);
      return true;
    }
  }
  return false;
}

/// Shortest Dubins path from pose a to pose b (x [m], y [m], heading [rad]) at turning
/// radius rho [m]. Invalid (valid == false) for non-finite poses or rho <= 0 / non-finite.
template <typename T>
GTO_HD DubinsPath<T> dubinsShortestPath(const Vector<T, 3>& a, const Vector<T, 3>& b, T rho) {
  DubinsPath<T> best;
  best.rho = rho;
  const bool finite = std::isfinite(a.template ve<0>()) && std::isfinite(a.template ve<1>()) &&
                      std::isfinite(a.template ve<2>()) && std::isfinite(b.template ve<0>()) &&
                      std::isfinite(b.template ve<1>()) && std::isfinite(b.template ve<2>());
  if (!finite || !(rho > T(0)) || !std::isfinite(rho)) return best;
  const T dx = b.template ve<0>() - a.template ve<0>();
  const T dy = b.template ve<1>() - a.template ve<1>();
  const T d = std::sqrt(dx * dx + dy * dy) / rho;
  // The frame angle is arbitrary when the positions coincide; atan2(0, 0) = 0 is fine.
  const T phi = std::atan2(dy, dx);
  const T alpha = detail::mod2pi(a.template ve<2>() - phi);
  const T beta = detail::mod2pi(b.template ve<2>() - phi);
  T bestLen = T(0);
  // Unrolled so that seg[] and best.seg[] stay in registers in device code.
  GTO_UNROLL
  for (int k = 0; k < kDubinsWordCount; ++k) {
    const DubinsWord w = static_cast<DubinsWord>(k);
    T seg[3];
    if (!dubinsWordSegments(w, d, alpha, beta, seg)) continue;
    const T len = seg[0] + seg[1] + seg[2];
    if (!best.valid || len < bestLen) {
      best.valid = true;
      best.word = w;
      best.seg[0] = seg[0];
      best.seg[1] = seg[1];
      best.seg[2] = seg[2];
      bestLen = len;
    }
  }
  return best;
}

/// Pose reached after arclength s [m] along path p from start pose a (exact arcs and lines);
/// s is clamped to [0, p.length()].
template <typename T>
GTO_HD Vector<T, 3> dubinsPoseAt(const DubinsPath<T>& p, const Vector<T, 3>& a, T s) {
  T x = a.template ve<0>(), y = a.template ve<1>(), th = a.template ve<2>();
  T rest = (s < T(0) ? T(0) : s) / p.rho;
  GTO_UNROLL
  for (int k = 0; k < 3; ++k) {
    const T len = rest < p.seg[k] ? rest : p.seg[k];
    rest -= len;
    const int turn = dubinsTurn(p.word, k);
    T s0, c0;
    gto::sincos(th, &s0, &c0);
    if (turn == 0) {
      x += p.rho * len * c0;
      y += p.rho * len * s0;
    } else {
      const T th1 = th + T(turn) * len;
      T s1, c1;
      gto::sincos(th1, &s1, &c1);
      x += T(turn) * p.rho * (s1 - s0);
      y -= T(turn) * p.rho * (c1 - c0);
      th = th1;
    }
  }
  Vector<T, 3> q;
  q.template ve<0>() = x;
  q.template ve<1>() = y;
  q.template ve<2>() = th;
  return q;
}

}  // namespace gto
