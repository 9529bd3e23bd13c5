/// @file
/// Sine and cosine that stay in registers on the device.
///
/// CUDA's sinf/cosf/sin/cos carry a Payne-Hanek reduction for huge arguments whose scratch
/// array lands in local memory: a kernel that calls two of them reports a 32-byte (float) or
/// 40-byte (double) stack frame, even though the path only runs for |x| > ~1e5. Our kernels
/// must not touch local memory, and our angles are moderate, so these functions reduce with
/// a three-part Cody-Waite split of pi/2 (fdlibm's pio2_1, pio2_2, pio2_2t: the first two
/// 33 bits each, so q times them is exact for |q| < 2^20) and evaluate minimax polynomials on [-pi/4, pi/4]
/// (fdlibm's for double, Cephes' for float).
///
/// Contract: within a few ulps of the true value for |x| <= 8192 (float) and |x| <= 1e6
/// (double): the split's leading part times the quadrant count is then exact. Headings and
/// rotation angles live far inside that range. Beyond it the result stays in [-1, 1] but
/// loses accuracy. NaN and infinity give NaN.
#pragma once

#include <type_traits>

#include "gto/config.h"

namespace gto {

namespace detail {

/// rint() that needs no library call on either side (ties may round either way; harmless
/// here, the reduced argument is then pi/4 in magnitude, still inside the kernels' range).
template <typename T>
GTO_HD_INLINE T roundNearest(T x) {
  return x >= T(0) ? static_cast<T>(static_cast<long long>(x + T(0.5)))
                   : -static_cast<T>(static_cast<long long>(-x + T(0.5)));
}

}  // namespace detail

/// sin(x) and cos(x) together, for float or double, without local memory on the device.
template <typename T>
GTO_HD_INLINE void sincos(T x, T* s, T* c) {
  static_assert(std::is_floating_point<T>::value, "gto::sincos needs float or double");
  if (!(x - x == T(0))) {  // NaN or infinity
    *s = *c = x - x;
    return;
  }
  T r, z, sr, cr;
  long long q;
  if constexpr (std::is_same<T, float>::value) {
    // Clamp before the integer conversion so that huge |x| cannot overflow it.
    const float xc = x > 1e9f ? 1e9f : (x < -1e9f ? -1e9f : x);
    const float qf = detail::roundNearest(xc * 0.63661977236758134f);
    q = static_cast<long long>(qf);
    r = ((xc - qf * 1.5703125f) - qf * 4.837512969970703125e-4f) - qf * 7.54978995489188216e-8f;
    z = r * r;
    sr = r + r * z * ((-1.9515295891e-4f * z + 8.3321608736e-3f) * z - 1.6666654611e-1f);
    cr = 1.0f - 0.5f * z +
         z * z * ((2.443315711809948e-5f * z - 1.388731625493765e-3f) * z + 4.166664568298827e-2f);
  } else {
    const double xc = x > 1e15 ? 1e15 : (x < -1e15 ? -1e15 : x);
    const double qd = detail::roundNearest(xc * 0.63661977236758134308);
    q = static_cast<long long>(qd);
    r = ((xc - qd * 1.57079632673412561417e+00) - qd * 6.07710050630396597660e-11) -
        qd * 2.02226624879595063154e-21;
    z = r * r;
    sr = r + r * z *
                 (-1.66666666666666324348e-01 +
                  z * (8.33333333332248946124e-03 +
                       z * (-1.98412698298579493134e-04 +
                            z * (2.75573137070700676789e-06 +
                                 z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10)))));
    cr = 1.0 - 0.5 * z +
         z * z *
             (4.16666666666666019037e-02 +
              z * (-1.38888888888741095749e-03 +
                   z * (2.48015872894767294178e-05 +
                        z * (-2.75573143513906633035e-07 +
                             z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11)))));
  }
  switch (q & 3) {
    case 0: *s = sr; *c = cr; break;
    case 1: *s = cr; *c = -sr; break;
    case 2: *s = -sr; *c = -cr; break;
    default: *s = -cr; *c = sr; break;
  }
}

/// sin(x) without local memory on the device (see sincos for the contract).
template <typename T>
GTO_HD_INLINE T sinRegs(T x) {
  T s, c;
  sincos(x, &s, &c);
  return s;
}

/// cos(x) without local memory on the device (see sincos for the contract).
template <typename T>
GTO_HD_INLINE T cosRegs(T x) {
  T s, c;
  sincos(x, &s, &c);
  return c;
}

}  // namespace gto
