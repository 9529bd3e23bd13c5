/// @file
/// Rotations for host and device: rotation vector <-> rotation matrix (Rodrigues), unit
/// quaternions, and the rotation-vector kinematics matrices (Diebel 2006, "Representing
/// attitude: Euler angles, unit quaternions, and rotation vectors", section on rotation
/// vectors; written here for our convention, which the tests derive by finite differences).
///
/// Convention (Eigen's): rotations are active; R maps body coordinates to world coordinates;
/// a rotation vector r = theta * axis gives R(r) = exp([r]x), the same matrix as Eigen's
/// AngleAxis(theta, axis); quaternions are Hamilton's (w, x, y, z) with R(q1 * q2) =
/// R(q1) R(q2), as Eigen's Quaternion. Body angular velocity omega: [omega]x = R^T dR/dt.
///
/// Accuracy: every function is smooth through theta = 0 (the coefficients sin(t)/t,
/// (1 - cos t)/t^2, (t - sin t)/t^3 and their kin switch to Taylor series below a threshold
/// where the closed form would cancel or divide 0 by 0), and matrix -> vector is accurate
/// near theta = pi (it goes through Shepperd's quaternion extraction, not acos of the trace).
#pragma once

#include "gto/config.h"
#include "gto/linalg/core.h"

namespace gto {

namespace detail {

/// Below this angle sin(t)/t is its series 1 - t^2/6 + t^4/120 (error t^6/5040 < 1e-22).
template <typename T>
constexpr T kSincSeriesAngle = T(1e-3);
/// Below this angle (t - sin t)/t^3 and (1 - (t/2)cot(t/2))/t^2 are series to t^8 (relative
/// error < 1e-14): above it their closed forms lose at most log10(6/t^2) ~ 2 digits.
template <typename T>
constexpr T kCancellingSeriesAngle = T(0.25);

/// sin(t)/t, smooth through t = 0.
template <typename T>
GTO_HD_INLINE T sinOverAngle(T t) {
  const T t2 = t * t;
  return t < kSincSeriesAngle<T> ? T(1) - t2 / T(6) * (T(1) - t2 / T(20)) : gto::sin(t) / t;
}

/// (1 - cos t)/t^2, computed as (sin(t/2)/(t/2))^2 / 2, which never cancels.
template <typename T>
GTO_HD_INLINE T oneMinusCosOverAngle2(T t) {
  const T s = sinOverAngle(T(0.5) * t);
  return T(0.5) * s * s;
}

/// (t - sin t)/t^3, smooth through t = 0.
template <typename T>
GTO_HD_INLINE T angleMinusSinOverAngle3(T t) {
  const T t2 = t * t;
  if (t < kCancellingSeriesAngle<T>)
    return T(1) / T(6) -
           t2 * (T(1) / T(120) -
                 t2 * (T(1) / T(5040) - t2 * (T(1) / T(362880) - t2 * (T(1) / T(39916800)))));
  return (t - gto::sin(t)) / (t2 * t);
}

/// (1 - (t/2) cot(t/2))/t^2, the K^2 coefficient of the inverse kinematics matrix; smooth
/// through t = 0, singular at t = 2 pi.
template <typename T>
GTO_HD_INLINE T inverseKinematicsCoefficient(T t) {
  const T t2 = t * t;
  if (t < kCancellingSeriesAngle<T>)
    return T(1) / T(12) +
           t2 * (T(1) / T(720) +
                 t2 * (T(1) / T(30240) + t2 * (T(1) / T(1209600) + t2 * (T(1) / T(47900160)))));
  const T h = T(0.5) * t;
  return (T(1) - h * gto::cos(h) / gto::sin(h)) / t2;
}

/// The rotation vector of an expression, evaluated (and checked to be a column 3-vector).
template <typename E, typename T, int R, int C>
GTO_HD_INLINE Vector<T, 3> rotationVectorArg(const ExprBase<E, T, R, C>& r) {
  checkSameShape<T, 3, 1, T, R, C>();
  return Vector<T, 3>(r);
}

}  // namespace detail

/// Rotation matrix R = exp([r]x) of a rotation vector r (angle |r| in radians about r/|r|),
/// by Rodrigues: R = I + sin(t)/t [r]x + (1 - cos t)/t^2 [r]x^2, t = |r|.
template <typename E, typename T, int R, int C>
GTO_HD Matrix<T, 3, 3> rotationMatrixFromVector(const ExprBase<E, T, R, C>& rIn) {
  const Vector<T, 3> r = detail::rotationVectorArg(rIn);
  const T t = r.norm();
  const Matrix<T, 3, 3> k = skew(r);
  return Matrix<T, 3, 3>::identity() + detail::sinOverAngle(t) * k +
         detail::oneMinusCosOverAngle2(t) * (k * k);
}

/// Matrix G(r) with omega = G(r) dr/dt: rotation-vector rates to body angular velocity.
/// G = I - (1 - cos t)/t^2 [r]x + (t - sin t)/t^3 [r]x^2 (SO(3)'s right Jacobian; the
/// world-frame rate matrix is its transpose, G(-r)).
template <typename E, typename T, int R, int C>
GTO_HD Matrix<T, 3, 3> rotationVectorRateToBodyRate(const ExprBase<E, T, R, C>& rIn) {
  const Vector<T, 3> r = detail::rotationVectorArg(rIn);
  const T t = r.norm();
  const Matrix<T, 3, 3> k = skew(r);
  return Matrix<T, 3, 3>::identity() - detail::oneMinusCosOverAngle2(t) * k +
         detail::angleMinusSinOverAngle3(t) * (k * k);
}

/// G(r)^-1, with dr/dt = G(r)^-1 omega: body angular velocity to rotation-vector rates.
/// G^-1 = I + [r]x / 2 + (1 - (t/2) cot(t/2))/t^2 [r]x^2; singular at t = 2 pi (keep t <= pi).
template <typename E, typename T, int R, int C>
GTO_HD Matrix<T, 3, 3> bodyRateToRotationVectorRate(const ExprBase<E, T, R, C>& rIn) {
  const Vector<T, 3> r = detail::rotationVectorArg(rIn);
  const T t = r.norm();
  const Matrix<T, 3, 3> k = skew(r);
  return Matrix<T, 3, 3>::identity() + T(0.5) * k +
         detail::inverseKinematicsCoefficient(t) * (k * k);
}

/// Quaternion w + x i + y j + z k (Hamilton). As a rotation it must be of unit norm;
/// q and -q are the same rotation.
template <typename T>
class Quaternion {
 public:
  /// Uninitialized (trivial, like Matrix).
  Quaternion() = default;
  /// w + x i + y j + z k.
  GTO_HD_INLINE Quaternion(T w, T x, T y, T z) : w_(w), v_(x, y, z) {}
  /// Scalar part w and vector part v.
  GTO_HD_INLINE Quaternion(T w, const Vector<T, 3>& v) : w_(w), v_(v) {}
  /// The identity rotation 1 + 0 i + 0 j + 0 k.
  GTO_HD_INLINE static Quaternion identity() { return Quaternion(T(1), T(0), T(0), T(0)); }

  /// Unit quaternion of rotation vector r: (cos(t/2), sin(t/2)/t r), t = |r|.
  template <typename E, int R, int C>
  GTO_HD static Quaternion fromRotationVector(const ExprBase<E, T, R, C>& rIn) {
    const Vector<T, 3> r = detail::rotationVectorArg(rIn);
    const T h = T(0.5) * r.norm();
    return Quaternion(gto::cos(h), (T(0.5) * detail::sinOverAngle(h)) * r);
  }

  /// Unit quaternion, w >= 0, of rotation matrix m by Shepperd's method: the largest of
  /// 4w^2, 4x^2, 4y^2, 4z^2 is taken from the diagonal, so no square root of a small
  /// difference is taken (accurate near t = 0 and t = pi). Normalized, so a slightly
  /// non-orthogonal m gives the nearest unit quaternion of its extraction.
  GTO_HD static Quaternion fromRotationMatrix(const Matrix<T, 3, 3>& m) {
    const T m00 = m.template me<0, 0>(), m11 = m.template me<1, 1>(), m22 = m.template me<2, 2>();
    const T trace = m00 + m11 + m22;
    Quaternion q;
    if (trace >= m00 && trace >= m11 && trace >= m22) {
      const T s = gto::sqrt(T(1) + trace), f = T(0.5) / s;  // s = 2|w|
      q = Quaternion(T(0.5) * s, (m.template me<2, 1>() - m.template me<1, 2>()) * f,
                     (m.template me<0, 2>() - m.template me<2, 0>()) * f,
                     (m.template me<1, 0>() - m.template me<0, 1>()) * f);
    } else if (m00 >= m11 && m00 >= m22) {
      const T s = gto::sqrt(T(1) + m00 - m11 - m22), f = T(0.5) / s;  // s = 2|x|
      q = Quaternion((m.template me<2, 1>() - m.template me<1, 2>()) * f, T(0.5) * s,
                     (m.template me<0, 1>() + m.template me<1, 0>()) * f,
                     (m.template me<0, 2>() + m.template me<2, 0>()) * f);
    } else if (m11 >= m22) {
      const T s = gto::sqrt(T(1) + m11 - m00 - m22), f = T(0.5) / s;  // s = 2|y|
      q = Quaternion((m.template me<0, 2>() - m.template me<2, 0>()) * f,
                     (m.template me<0, 1>() + m.template me<1, 0>()) * f, T(0.5) * s,
                     (m.template me<1, 2>() + m.template me<2, 1>()) * f);
    } else {
      const T s = gto::sqrt(T(1) + m22 - m00 - m11), f = T(0.5) / s;  // s = 2|z|
      q = Quaternion((m.template me<1, 0>() - m.template me<0, 1>()) * f,
                     (m.template me<0, 2>() + m.template me<2, 0>()) * f,
                     (m.template me<1, 2>() + m.template me<2, 1>()) * f, T(0.5) * s);
    }
    const T sign = q.w_ < T(0) ? T(-1) : T(1);
    return Quaternion(sign * q.w_, sign * q.v_).normalized();
  }

  /// Scalar part.
  GTO_HD_INLINE T w() const { return w_; }
  /// i component.
  GTO_HD_INLINE T x() const { return v_.template ve<0>(); }
  /// j component.
  GTO_HD_INLINE T y() const { return v_.template ve<1>(); }
  /// k component.
  GTO_HD_INLINE T z() const { return v_.template ve<2>(); }
  /// Vector part (x, y, z).
  GTO_HD_INLINE const Vector<T, 3>& vec() const { return v_; }

  /// w^2 + x^2 + y^2 + z^2.
  GTO_HD_INLINE T squaredNorm() const { return w_ * w_ + v_.squaredNorm(); }
  /// Euclidean norm.
  GTO_HD_INLINE T norm() const { return gto::sqrt(squaredNorm()); }
  /// This quaternion scaled to unit norm (undefined for the zero quaternion).
  GTO_HD_INLINE Quaternion normalized() const {
    const T inv = T(1) / norm();
    return Quaternion(w_ * inv, v_ * inv);
  }
  /// Scales this quaternion to unit norm in place.
  GTO_HD_INLINE void normalize() { *this = normalized(); }
  /// Conjugate (w, -v): the inverse rotation of a unit quaternion.
  GTO_HD_INLINE Quaternion conjugate() const { return Quaternion(w_, -v_); }

  /// Hamilton product: as rotations, R(a * b) = R(a) R(b) (b applied first).
  GTO_HD_INLINE friend Quaternion operator*(const Quaternion& a, const Quaternion& b) {
    return Quaternion(a.w_ * b.w_ - dot(a.v_, b.v_), a.w_ * b.v_ + b.w_ * a.v_ + cross(a.v_, b.v_));
  }

  /// Rotates p: the vector part of q (0, p) q^*, as p + w t + v x t with t = 2 v x p
  /// (15 multiplications fewer than forming the matrix). Needs a unit quaternion.
  template <typename E, int R, int C>
  GTO_HD Vector<T, 3> rotate(const ExprBase<E, T, R, C>& pIn) const {
    const Vector<T, 3> p = detail::rotationVectorArg(pIn);
    const Vector<T, 3> t = T(2) * cross(v_, p);
    return p + w_ * t + cross(v_, t);
  }

  /// Rotation matrix (w^2 - v.v) I + 2 v v^T + 2 w [v]x (for a unit quaternion).
  GTO_HD Matrix<T, 3, 3> toRotationMatrix() const {
    return (w_ * w_ - v_.squaredNorm()) * Matrix<T, 3, 3>::identity() + T(2) * outer(v_, v_) +
           (T(2) * w_) * skew(v_);
  }

  /// Rotation vector with angle in [0, pi]: t = 2 atan2(|v|, |w|) about sign(w) v / |v|.
  /// Scale-free (q need not be unit); smooth through t = 0, where t/|v| -> 2/|w|.
  GTO_HD Vector<T, 3> toRotationVector() const {
    // q and -q are the same rotation; w >= 0 picks the one with angle <= pi.
    const T sign = w_ < T(0) ? T(-1) : T(1);
    const T w = sign * w_;
    const T n = v_.norm();
    T scale;  // t / |v|, times sign
    if (n < detail::kSincSeriesAngle<T> * w) {
      // atan(u)/u = 1 - u^2/3 + u^4/5 - ..., u = n / w < 1e-3: two terms are exact here.
      const T u = n / w;
      scale = T(2) / w * (T(1) - u * u / T(3));
    } else {
      scale = T(2) * gto::atan2(n, w) / n;
    }
    return (sign * scale) * v_;
  }

 private:
  T w_;             ///< Scalar part.
  Vector<T, 3> v_;  ///< Vector part (x, y, z).
};

/// Rotation vector (angle in [0, pi]) of rotation matrix m, through its quaternion, so it is
/// accurate near angle 0 and near pi. At exactly pi either of the two opposite vectors.
template <typename T>
GTO_HD Vector<T, 3> rotationVectorFromMatrix(const Matrix<T, 3, 3>& m) {
  return Quaternion<T>::fromRotationMatrix(m).toRotationVector();
}

}  // namespace gto
