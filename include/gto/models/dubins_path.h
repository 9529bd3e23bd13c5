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
///
/// Nor does a degenerate pair get a spurious loop: where the goal lies on one of the start's
/// turning circles (every sub-path of an arc) or a straight part is very short, the words'
/// formulas are ill-conditioned (an arbitrary split between two arcs, a segment of 2 pi - tiny
/// that should be 0, a straight part of sqrt(roundoff), two touching circles found apart);
/// dubinsShortestPath repairs that by letting the single arcs, the words with such segments
/// set to 0 and the words infeasible by roundoff compete, each checked by driving it to its
/// end pose.
#pragma once

#include <cmath>
#include <cstdint>

#include "gto/config.h"
#include "gto/linalg/matrix.h"
#include "gto/linalg/scalar_math.h"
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

/// sqrt(epsilon<T>()): the error of a square root of a roundoff-level difference.
template <typename T>
GTO_HD_INLINE constexpr T sqrtEpsilon() {
  return sizeof(T) == sizeof(float) ? T(3.4526698300124390840e-4) : T(1.4901161193847656e-8);
}

/// How far a repair candidate of dubinsShortestPath may end from the goal, relative to 1 + d
/// (that is, to rho + distance): sqrt(eps) / 16, about 9e-10 (double) and 2e-5 (float).
/// Correctly computed paths end within a few tens of eps (1 + d) of the goal; the ones to
/// reject miss it by ~sqrt(eps) (LSR/RSL at a tangency, whose straight part is the square root
/// of a roundoff-level difference and whose arcs shift by half of it) or by a real segment of
/// up to the snap window (a near-2-pi arc that is not roundoff, set to 0). The tolerance sits
/// between the two; it is also the "same pose" scale below which a loop is not worth 2 pi rho.
template <typename T>
GTO_HD_INLINE constexpr T dubinsEndTolerance() {
  return sqrtEpsilon<T>() / T(16);
}

/// Segments within this of 2 pi [rad] are also tried as 0 (the candidate is then verified):
/// 64 sqrt(eps), about 1e-6 (double) and 0.02 (float). It must cover the roundoff of a
/// segment that should be 0: up to ~4 eps (1 + d) / p for LSL/RSR with a straight part p
/// (the direction of that part is atan2 of a vector of length p), and shorter straights than
/// dubinsEndTolerance() (1 + d) are covered by the single-arc candidates instead.
template <typename T>
GTO_HD_INLINE constexpr T dubinsSnapWindow() {
  return T(64) * sqrtEpsilon<T>();
}

/// Angle wrapped to [0, 2 pi); values within 4 ulps of 2 pi map to 0, since a full loop is
/// never part of a shortest path and roundoff must not add one. (Segments further below
/// 2 pi that should be 0 are dubinsShortestPath's repair candidates; a wider guard here
/// would move the headings alpha and beta, and the segments, by more than its end tolerance
/// in float: 64 ulps of 2 pi are 5e-5 rad.)
template <typename T>
GTO_HD_INLINE T mod2pi(T a) {
  const T twoPi = T(6.283185307179586476925286766559);
  T r = a - twoPi * std::floor(a / twoPi);
  if (r < T(0)) r += twoPi;
  if (r >= twoPi - T(4) * epsilon<T>() * twoPi) r = T(0);
  return r;
}

/// How a word fits a pair (dubinsWordSegmentsLoose).
enum class WordFit : std::uint8_t {
  kNone,   ///< the word does not exist for this pair
  kExact,  ///< it exists (within roundoff: dubinsWordSegments' answer)
  kLoose   ///< it exists only with its condition relaxed by `loose`; evaluated at the boundary
};

/// dubinsWordSegments with a second, looser feasibility margin: LSR and RSL with p^2 > -loose
/// (p set to 0: the two circles touch) and RLR and LRL with |c| <= 1 + loose (c clamped) are
/// evaluated too, reported as kLoose. dubinsWordSegments' own margin, 1024 eps (4 + d^2),
/// assumes exact normalized inputs; where the poses are far from the origin (|x| >> rho)
/// their rounding, eps |x| / rho in these units, can put a pair that is really two touching
/// arcs (a sub-path across an LR or RL junction) outside it.
/// The sines and cosines of a normalized pair's headings that every word's formulas use.
template <typename T>
struct DubinsPairTrig {
  T sa, ca;    ///< sin, cos of alpha
  T sb, cb;    ///< sin, cos of beta
  T sab, cab;  ///< sin, cos of alpha - beta
  /// Of headings alpha and beta; gto::sincos keeps device code free of local memory (see
  /// sincos.h).
  GTO_HD_INLINE DubinsPairTrig(T alpha, T beta) {
    gto::sincos(alpha, &sa, &ca);
    gto::sincos(beta, &sb, &cb);
    gto::sincos(alpha - beta, &sab, &cab);
  }
};

/// dubinsWordSegmentsLoose with the pair's trigonometry given: dubinsShortestPath takes it
/// once for the six words (it was 18 sincos an edge, a good part of the CUDA backend's
/// packing on the host).
template <typename T>
GTO_HD WordFit dubinsWordSegmentsLoose(DubinsWord w, T d, T alpha, T beta, const DubinsPairTrig<T>& trig, T loose,
                                       T seg[3]) {
  const T tol = T(1024) * epsilon<T>() * (T(4) + d * d);
  const T wide = loose > tol ? loose : tol;
  const T sa = trig.sa, ca = trig.ca, sb = trig.sb, cb = trig.cb, cab = trig.cab;
  const T twoPi = T(6.283185307179586476925286766559);
  const T shortP2 = T(16) * sqrtEpsilon<T>() * (T(4) + d * d);  // see LSL
  switch (w) {
    // LSL and RSR: the straight part joins two circles of equal turn; its length p is the
    // distance between their centers (vx, vy) and its heading th the vector's angle. The
    // expanded p^2 errs by ~eps (4 + d^2), a large relative error for a short straight part
    // (p ~ 1e-8 where it should be 0: the path then misses the goal by that). Where that
    // error exceeds sqrt(eps) / 16 relative, the vector's own norm, consistent with th, is
    // used instead; elsewhere the expanded form is accurate enough and keeps earlier results
    // bit for bit. Either word always exists.
    case DubinsWord::kLSL: {
      const T vx = d + sa - sb, vy = cb - ca;
      T p2 = T(2) + d * d - T(2) * cab + T(2) * d * (sa - sb);
      if (p2 < shortP2) p2 = vx * vx + vy * vy;
      const T th = std::atan2(vy, vx);
      seg[0] = mod2pi(th - alpha);
      seg[1] = std::sqrt(p2);
      seg[2] = mod2pi(beta - th);
      return WordFit::kExact;
    }
    case DubinsWord::kRSR: {
      const T vx = d - sa + sb, vy = ca - cb;
      T p2 = T(2) + d * d - T(2) * cab + T(2) * d * (sb - sa);
      if (p2 < shortP2) p2 = vx * vx + vy * vy;
      const T th = std::atan2(vy, vx);
      seg[0] = mod2pi(alpha - th);
      seg[1] = std::sqrt(p2);
      seg[2] = mod2pi(th - beta);
      return WordFit::kExact;
    }
    // LSR and RSL: p^2 slightly negative (roundoff at a tangency) is taken as 0.
    case DubinsWord::kLSR: {
      const T p2 = T(-2) + d * d + T(2) * cab + T(2) * d * (sa + sb);
      if (!(p2 > -wide)) return WordFit::kNone;
      const T p = p2 >= T(0) ? std::sqrt(p2) : T(0);
      const T th = std::atan2(-ca - cb, d + sa + sb) - std::atan2(T(-2), p);
      seg[0] = mod2pi(th - alpha);
      seg[1] = p;
      seg[2] = mod2pi(th - beta);
      return p2 > -tol ? WordFit::kExact : WordFit::kLoose;
    }
    case DubinsWord::kRSL: {
      const T p2 = T(-2) + d * d + T(2) * cab - T(2) * d * (sa + sb);
      if (!(p2 > -wide)) return WordFit::kNone;
      const T p = p2 >= T(0) ? std::sqrt(p2) : T(0);
      const T th = std::atan2(ca + cb, d - sa - sb) - std::atan2(T(2), p);
      seg[0] = mod2pi(alpha - th);
      seg[1] = p;
      seg[2] = mod2pi(beta - th);
      return p2 > -tol ? WordFit::kExact : WordFit::kLoose;
    }
    case DubinsWord::kRLR: {
      T c = (T(6) - d * d + T(2) * cab + T(2) * d * (sa - sb)) / T(8);
      if (c > T(1) + wide || c < T(-1) - wide) return WordFit::kNone;
      const bool exact = !(c > T(1) + tol || c < T(-1) - tol);
      c = c > T(1) ? T(1) : (c < T(-1) ? T(-1) : c);
      const T p = mod2pi(twoPi - std::acos(c));
      seg[0] = mod2pi(alpha - std::atan2(ca - cb, d - sa + sb) + p / T(2));
      seg[1] = p;
      seg[2] = mod2pi(alpha - beta - seg[0] + p);
      return exact ? WordFit::kExact : WordFit::kLoose;
    }
    case DubinsWord::kLRL: {
      T c = (T(6) - d * d + T(2) * cab + T(2) * d * (sb - sa)) / T(8);
      if (c > T(1) + wide || c < T(-1) - wide) return WordFit::kNone;
      const bool exact = !(c > T(1) + tol || c < T(-1) - tol);
      c = c > T(1) ? T(1) : (c < T(-1) ? T(-1) : c);
      const T p = mod2pi(twoPi - std::acos(c));
      seg[0] = mod2pi(-alpha - std::atan2(ca - cb, d + sa - sb) + p / T(2));
      seg[1] = p;
      seg[2] = mod2pi(beta - alpha - seg[0] + p);
      return exact ? WordFit::kExact : WordFit::kLoose;
    }
  }
  return WordFit::kNone;
}

/// dubinsWordSegmentsLoose of one word, its pair's trigonometry taken here.
template <typename T>
GTO_HD WordFit dubinsWordSegmentsLoose(DubinsWord w, T d, T alpha, T beta, T loose, T seg[3]) {
  return dubinsWordSegmentsLoose(w, d, alpha, beta, DubinsPairTrig<T>(alpha, beta), loose, seg);
}

}  // namespace detail

/// Segment lengths of word w for the normalized problem: start at the origin with heading
/// alpha, goal at (d, 0) with heading beta (d = distance / rho). Returns false if w does
/// not exist for this pair.
template <typename T>
GTO_HD bool dubinsWordSegments(DubinsWord w, T d, T alpha, T beta, T seg[3]) {
  return detail::dubinsWordSegmentsLoose(w, d, alpha, beta, T(0), seg) == detail::WordFit::kExact;
}

namespace detail {

/// Moves pose (x, y, th) along one segment: turn +1 (left), 0 (straight) or -1 (right),
/// length len in units of rho, exact arcs and lines.
template <typename T>
GTO_HD_INLINE void dubinsAdvance(int turn, T len, T rho, T* x, T* y, T* th) {
  T s0, c0;
  gto::sincos(*th, &s0, &c0);
  if (turn == 0) {
    *x += rho * len * c0;
    *y += rho * len * s0;
  } else {
    const T th1 = *th + T(turn) * len;
    T s1, c1;
    gto::sincos(th1, &s1, &c1);
    *x += T(turn) * rho * (s1 - s0);
    *y -= T(turn) * rho * (c1 - c0);
    *th = th1;
  }
}

/// How far word w with segments seg ends from the goal of the normalized problem (start at
/// the origin with heading alpha, goal (d, 0) with heading beta, rho = 1): the sum of the
/// absolute position and heading (mod 2 pi) errors, in units of rho.
template <typename T>
GTO_HD_INLINE T dubinsEndError(DubinsWord w, const T seg[3], T d, T alpha, T beta) {
  const T twoPi = T(6.283185307179586476925286766559);
  T x = T(0), y = T(0), th = alpha;
  GTO_UNROLL
  for (int k = 0; k < 3; ++k) dubinsAdvance(dubinsTurn(w, k), seg[k], T(1), &x, &y, &th);
  T e = th - beta;
  e -= twoPi * std::floor(e / twoPi + T(0.5));
  return gto::abs(x - d) + gto::abs(y) + gto::abs(e);
}

/// Makes candidate (w; s0, s1, s2) the best path if it ends within tol of the normalized
/// goal and either the best path does not (*bestOk false) or the candidate's merit, length
/// plus end error (units of rho), is below *bestMerit.
template <typename T>
GTO_HD_INLINE void dubinsConsider(DubinsWord w, T s0, T s1, T s2, T d, T alpha, T beta, T tol,
                                  DubinsPath<T>* best, T* bestMerit, bool* bestOk) {
  const T len = s0 + s1 + s2;
  if (*bestOk && !(len < *bestMerit)) return;  // merit >= length: it cannot win
  const T seg[3] = {s0, s1, s2};
  const T err = dubinsEndError(w, seg, d, alpha, beta);
  const T merit = len + err;
  if (!(err <= tol) || (*bestOk && !(merit < *bestMerit))) return;
  best->word = w;
  best->seg[0] = s0;
  best->seg[1] = s1;
  best->seg[2] = s2;
  *bestMerit = merit;
  *bestOk = true;
}

}  // namespace detail

/// Shortest Dubins path from pose a to pose b (x [m], y [m], heading [rad]) at turning
/// radius rho [m]. Invalid (valid == false) for non-finite poses or rho <= 0 / non-finite.
///
/// The shortest of the six words, repaired where their formulas are ill-conditioned (goal on
/// a turning circle of the start, very short straight part). Repair candidates: the single
/// left and right arcs (possible only for d <= 2 rho), each word with its arcs within
/// dubinsSnapWindow() of 2 pi set to 0, the words infeasible only by roundoff and, if the
/// shortest word itself misses b by more than dubinsEndTolerance() (rho + distance), the
/// other words. A candidate counts only if it ends within that tolerance of b; it replaces
/// the shortest word if that one does not, or if it has a smaller length plus end error.
/// On generic pairs no candidate qualifies: the result is the shortest word's, bit for bit.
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
  // Both loops unrolled so that segs[][] and best.seg[] stay in registers in device code.
  T segs[kDubinsWordCount][3];
  detail::WordFit fit[kDubinsWordCount];
  // LSR/RSL/RLR/LRL that miss feasibility by no more than the roundoff of the normalized
  // problem are repair candidates too: dubinsWordSegments' own margin, 1024 eps (4 + d^2),
  // plus 16 eps (4 + d^2) times the poses' magnitude (over rho for positions, in radians for
  // headings), since their rounding moves d, alpha and beta by ~eps times that.
  const T magnitude = (gto::abs(a.template ve<0>()) + gto::abs(a.template ve<1>()) +
                       gto::abs(b.template ve<0>()) + gto::abs(b.template ve<1>())) / rho +
                      gto::abs(a.template ve<2>()) + gto::abs(b.template ve<2>());
  const T loose = detail::epsilon<T>() * (T(1024) + T(16) * magnitude) * (T(4) + d * d);
  const detail::DubinsPairTrig<T> trig(alpha, beta);
  GTO_UNROLL
  for (int k = 0; k < kDubinsWordCount; ++k) {
    const DubinsWord w = static_cast<DubinsWord>(k);
    fit[k] = detail::dubinsWordSegmentsLoose(w, d, alpha, beta, trig, loose, segs[k]);
    if (fit[k] != detail::WordFit::kExact) continue;
    const T len = segs[k][0] + segs[k][1] + segs[k][2];
    if (!best.valid || len < bestLen) {
      best.valid = true;
      best.word = w;
      best.seg[0] = segs[k][0];
      best.seg[1] = segs[k][1];
      best.seg[2] = segs[k][2];
      bestLen = len;
    }
  }
  if (!best.valid) return best;  // (LSL always exists; kept for safety)

  // Repair candidates. A path that ends within the tolerance beats one that does not; among
  // those that do, merit = length + end error (units of rho) decides, so that a candidate
  // shorter by less than its extra end error does not win: the accurate one wins near-ties,
  // and the result is at most the tolerance longer than the shortest one that qualifies. If
  // none does, the shortest word stays.
  const T twoPi = T(6.283185307179586476925286766559);
  const T tol = detail::dubinsEndTolerance<T>() * (T(1) + d);
  const T snapAbove = twoPi - detail::dubinsSnapWindow<T>();
  const DubinsWord shortest = best.word;
  const T shortestErr = detail::dubinsEndError(best.word, best.seg, d, alpha, beta);
  const bool shortestOk = shortestErr <= tol;
  bool bestOk = shortestOk;
  T bestMerit = bestLen + shortestErr;
  GTO_UNROLL
  for (int k = 0; k < kDubinsWordCount; ++k) {
    const DubinsWord w = static_cast<DubinsWord>(k);
    if (fit[k] == detail::WordFit::kNone) continue;
    T c0 = segs[k][0], c1 = segs[k][1], c2 = segs[k][2];
    // The other words if the shortest one misses the goal; words that exist only loosely.
    if (fit[k] == detail::WordFit::kLoose || (!shortestOk && w != shortest))
      detail::dubinsConsider(w, c0, c1, c2, d, alpha, beta, tol, &best, &bestMerit, &bestOk);
    bool snapped = false;
    if (w == DubinsWord::kLSL || w == DubinsWord::kRSR) {
      // The arcs' sum is their net turn, well-conditioned; only its split, set by the heading
      // th of the straight part (the angle of a vector of length p), is not. An arc of
      // 2 pi - delta is a turn of -delta: it goes into the other arc. That turns the straight
      // part by delta, which moves the end by about p delta, where setting the arc to 0 alone
      // would miss the goal's heading by delta.
      if (c0 > snapAbove || c2 > snapAbove) {
        T turn = detail::mod2pi(c0 + c2);
        if (turn > snapAbove) turn = T(0);
        const bool first = c0 >= c2;
        c0 = first ? T(0) : turn;
        c2 = first ? turn : T(0);
        snapped = true;
      }
    } else {
      // Each arc near 2 pi is set to 0 and the end check decides. (An outer arc is near 2 pi
      // where the path is really two arcs; the middle arc of RLR/LRL only where the outer
      // circles coincide: goal on a turning circle of the start.)
      const bool middle = (w == DubinsWord::kRLR || w == DubinsWord::kLRL) && c1 > snapAbove;
      snapped = c0 > snapAbove || middle || c2 > snapAbove;
      if (c0 > snapAbove) c0 = T(0);
      if (middle) c1 = T(0);
      if (c2 > snapAbove) c2 = T(0);
    }
    if (!snapped) continue;
    detail::dubinsConsider(w, c0, c1, c2, d, alpha, beta, tol, &best, &bestMerit, &bestOk);
  }
  // A single arc's chord is at most its diameter, 2 rho.
  if (d <= T(2) + tol) {
    detail::dubinsConsider(DubinsWord::kLSL, detail::mod2pi(beta - alpha), T(0), T(0), d,
                           alpha, beta, tol, &best, &bestMerit, &bestOk);
    detail::dubinsConsider(DubinsWord::kRSR, detail::mod2pi(alpha - beta), T(0), T(0), d,
                           alpha, beta, tol, &best, &bestMerit, &bestOk);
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
    detail::dubinsAdvance(dubinsTurn(p.word, k), len, p.rho, &x, &y, &th);
  }
  Vector<T, 3> q;
  q.template ve<0>() = x;
  q.template ve<1>() = y;
  q.template ve<2>() = th;
  return q;
}

/// Poses along one path at many arclengths (a warm start's knots): the poses after the first
/// one and two segments are computed once, so a pose costs the advance along its own segment
/// instead of three. Each pose has dubinsPoseAt's value (the same operations, less the advances
/// of length zero after the pose's segment, which change at most the sign of a zero). The pose
/// of a segment is picked by selects, not by a runtime index, so that a kernel keeps the
/// sampler in registers (the CUDA backend samples warm starts with it, a thread a knot).
template <typename T>
class DubinsPathSampler {
 public:
  /// Sampler of path p from start pose a.
  GTO_HD DubinsPathSampler(const DubinsPath<T>& p, const Vector<T, 3>& a) : p_(p) {
    x_[0] = a.template ve<0>();
    y_[0] = a.template ve<1>();
    th_[0] = a.template ve<2>();
    GTO_UNROLL
    for (int k = 0; k < 2; ++k) {
      x_[k + 1] = x_[k];
      y_[k + 1] = y_[k];
      th_[k + 1] = th_[k];
      detail::dubinsAdvance(dubinsTurn(p.word, k), p.seg[k], p.rho, &x_[k + 1], &y_[k + 1], &th_[k + 1]);
    }
  }

  /// Pose reached after arclength s [m], as dubinsPoseAt(p, a, s).
  GTO_HD Vector<T, 3> at(T s) const {
    T rest = (s < T(0) ? T(0) : s) / p_.rho;
    // The segment of s: dubinsPoseAt's walk, which takes a segment whole unless rest < its length.
    int m = 0;
    if (!(rest < p_.seg[0])) {
      rest -= p_.seg[0];
      m = 1;
      if (!(rest < p_.seg[1])) {
        rest -= p_.seg[1];
        m = 2;
      }
    }
    const T seg = m == 0 ? p_.seg[0] : (m == 1 ? p_.seg[1] : p_.seg[2]);
    T x = m == 0 ? x_[0] : (m == 1 ? x_[1] : x_[2]);
    T y = m == 0 ? y_[0] : (m == 1 ? y_[1] : y_[2]);
    T th = m == 0 ? th_[0] : (m == 1 ? th_[1] : th_[2]);
    detail::dubinsAdvance(dubinsTurn(p_.word, m), rest < seg ? rest : seg, p_.rho, &x, &y, &th);
    Vector<T, 3> q;
    q.template ve<0>() = x;
    q.template ve<1>() = y;
    q.template ve<2>() = th;
    return q;
  }

 private:
  DubinsPath<T> p_;
  T x_[3], y_[3], th_[3];  ///< pose at the start of segment k
};

}  // namespace gto
