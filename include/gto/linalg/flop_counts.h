/// @file
/// FlopCounts: floating-point operations by kind, as Counted<T> (linalg/counted.h) tallies
/// them; a plain struct, so that interfaces can take one without the host-only wrapper.
#pragma once

#include <cstdint>

namespace gto {

/// Floating-point operations by kind (comparisons, negations and copies are not counted).
struct FlopCounts {
  std::uint64_t add = 0;      ///< additions and subtractions
  std::uint64_t mul = 0;      ///< multiplications
  std::uint64_t fma = 0;      ///< fused multiply-adds (gto::fmadd), two FLOPs each
  std::uint64_t div = 0;      ///< divisions
  std::uint64_t sqrt = 0;     ///< square roots
  std::uint64_t special = 0;  ///< log, exp, sin, cos, atan2, ... (one a function value)

  /// FLOPs: add + mul + 2 fma + div + sqrt, the convention of LINPACK-style rates and of
  /// Nsight Compute's sass FLOP metrics for the first three (special functions apart).
  std::uint64_t flops() const { return add + mul + 2 * fma + div + sqrt; }
  /// Adds another tally (a thread's, a start's) to this one.
  FlopCounts& operator+=(const FlopCounts& o) {
    add += o.add;
    mul += o.mul;
    fma += o.fma;
    div += o.div;
    sqrt += o.sqrt;
    special += o.special;
    return *this;
  }
  /// The operations done between an earlier reading of a running tally (o) and this one.
  FlopCounts operator-(const FlopCounts& o) const {
    FlopCounts d;
    d.add = add - o.add;
    d.mul = mul - o.mul;
    d.fma = fma - o.fma;
    d.div = div - o.div;
    d.sqrt = sqrt - o.sqrt;
    d.special = special - o.special;
    return d;
  }
};

}  // namespace gto
