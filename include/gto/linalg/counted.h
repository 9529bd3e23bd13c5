/// @file
/// Counted<T>: a float or double that tallies the arithmetic done with it, so that a run of the
/// block solver on the CPU block runner measures the floating-point work of the kernel's
/// algorithm (bench_trajopt's FLOP rates). Host only. It holds one T (same size and alignment,
/// so workspace layouts do not change) and rounds every operation exactly as T does, so a
/// counted solve takes the same branches and iterations as the plain one.
///
/// Include this header before any other gto header in a translation unit that instantiates
/// code for Counted<T>: qualified calls such as gto::sqrt(x) inside templates see only the
/// overloads declared before the template's definition. Out of order, the build fails for
/// Counted<T> (no overload matches); it cannot count wrongly.
#pragma once

#if defined(__CUDACC__)
#error "gto/linalg/counted.h is host-only (it tallies into a thread_local counter)"
#endif

#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "gto/linalg/flop_counts.h"
#include "gto/linalg/scalar_math.h"
#include "gto/linalg/sincos.h"

namespace gto {

/// The calling thread's running tally: every Counted operation on this thread adds to it.
inline FlopCounts& flopTally() {
  thread_local FlopCounts tally;
  return tally;
}

/// A T (float or double) whose arithmetic adds to flopTally().
template <typename T>
class Counted {
  static_assert(std::is_floating_point<T>::value, "Counted<T> wraps float or double");

 public:
  /// Uninitialized, as a T is (trivial: workspaces and matrices of it stay trivial).
  Counted() = default;
  /// From any arithmetic value, converted as T(u) would be (literals, int counts).
  template <typename U, typename = std::enable_if_t<std::is_arithmetic<U>::value>>
  constexpr Counted(U u) : v_(T(u)) {}  // NOLINT: implicit, as a built-in conversion is

  /// To any arithmetic type, as a static_cast of T would be.
  template <typename U, typename = std::enable_if_t<std::is_arithmetic<U>::value>>
  constexpr explicit operator U() const {
    return U(v_);
  }
  /// The plain value.
  constexpr T value() const { return v_; }

  /// Unary minus (a sign flip, not counted).
  friend Counted operator-(Counted a) { return raw(-a.v_); }
  /// Unary plus.
  friend Counted operator+(Counted a) { return a; }
  /// a + b (one add).
  friend Counted operator+(Counted a, Counted b) {
    ++flopTally().add;
    return raw(a.v_ + b.v_);
  }
  /// a - b (one add).
  friend Counted operator-(Counted a, Counted b) {
    ++flopTally().add;
    return raw(a.v_ - b.v_);
  }
  /// a * b (one mul).
  friend Counted operator*(Counted a, Counted b) {
    ++flopTally().mul;
    return raw(a.v_ * b.v_);
  }
  /// a / b (one div).
  friend Counted operator/(Counted a, Counted b) {
    ++flopTally().div;
    return raw(a.v_ / b.v_);
  }
  /// a += b.
  Counted& operator+=(Counted b) { return *this = *this + b; }
  /// a -= b.
  Counted& operator-=(Counted b) { return *this = *this - b; }
  /// a *= b.
  Counted& operator*=(Counted b) { return *this = *this * b; }
  /// a /= b.
  Counted& operator/=(Counted b) { return *this = *this / b; }
  /// Comparisons, as T's (not counted).
  friend bool operator<(Counted a, Counted b) { return a.v_ < b.v_; }
  /// a > b.
  friend bool operator>(Counted a, Counted b) { return a.v_ > b.v_; }
  /// a <= b.
  friend bool operator<=(Counted a, Counted b) { return a.v_ <= b.v_; }
  /// a >= b.
  friend bool operator>=(Counted a, Counted b) { return a.v_ >= b.v_; }
  /// a == b.
  friend bool operator==(Counted a, Counted b) { return a.v_ == b.v_; }
  /// a != b.
  friend bool operator!=(Counted a, Counted b) { return a.v_ != b.v_; }

  /// A Counted holding t, made without counting anything.
  static Counted raw(T t) {
    Counted c;
    c.v_ = t;
    return c;
  }

 private:
  T v_;
};

/// Counted<T> is T underneath (the solver's float-only paths follow it).
template <typename T>
struct ScalarBase<Counted<T>> {
  using type = T;  ///< the wrapped type
};

/// Machine epsilon per scalar type (defined in linalg/factor_common.h).
template <typename T>
struct Epsilon;
/// Machine epsilon of Counted<T>: T's (linalg/factor_common.h).
template <typename T>
struct Epsilon<Counted<T>> : Epsilon<T> {};

#define GTO_COUNTED_MATH_(name, field)                             \
  /** name(x), counted as one field operation. */                  \
  template <typename T>                                            \
  Counted<T> name(Counted<T> x) {                                  \
    ++flopTally().field;                                           \
    return Counted<T>::raw(gto::name(x.value()));                  \
  }
GTO_COUNTED_MATH_(sqrt, sqrt)
GTO_COUNTED_MATH_(exp, special)
GTO_COUNTED_MATH_(log, special)
GTO_COUNTED_MATH_(sin, special)
GTO_COUNTED_MATH_(cos, special)
GTO_COUNTED_MATH_(tan, special)
GTO_COUNTED_MATH_(asin, special)
GTO_COUNTED_MATH_(acos, special)
GTO_COUNTED_MATH_(atan, special)
#undef GTO_COUNTED_MATH_

/// |x| (a sign operation, not counted).
template <typename T>
Counted<T> abs(Counted<T> x) {
  return Counted<T>::raw(gto::abs(x.value()));
}
/// floor(x) (a rounding, not counted).
template <typename T>
Counted<T> floor(Counted<T> x) {
  return Counted<T>::raw(gto::floor(x.value()));
}
/// atan2(y, x), one special function value.
template <typename T>
Counted<T> atan2(Counted<T> y, Counted<T> x) {
  ++flopTally().special;
  return Counted<T>::raw(gto::atan2(y.value(), x.value()));
}
/// a * b + c rounded once: one fma (two FLOPs), as the kernel's FFMA/DFMA.
template <typename T>
Counted<T> fmadd(Counted<T> a, Counted<T> b, Counted<T> c) {
  ++flopTally().fma;
  return Counted<T>::raw(gto::fmadd(a.value(), b.value(), c.value()));
}
/// sin and cos of x together: two special function values.
template <typename T>
void sincos(Counted<T> x, Counted<T>* s, Counted<T>* c) {
  flopTally().special += 2;
  T sv, cv;
  gto::sincos(x.value(), &sv, &cv);
  *s = Counted<T>::raw(sv);
  *c = Counted<T>::raw(cv);
}

}  // namespace gto

namespace std {
/// numeric_limits of Counted<T> are T's.
template <typename T>
class numeric_limits<gto::Counted<T>> : public numeric_limits<T> {};
}  // namespace std
