// Rotations against Eigen (AngleAxis, Quaternion), float and double, seeded random rotation
// vectors including tiny angles (1e-7 .. 0) and angles near pi; the kinematics matrices
// against central finite differences of R(r(t)), which fixes their sign convention.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "gto/linalg/rotation.h"
#include "linalg/decomp_test_util.h"

namespace {

using gto::fromEigen;
using gto::test::maxRelDiff;
using gto::toEigen;

constexpr double kPi = 3.14159265358979323846;

/// Random unit axis.
Eigen::Vector3d randomAxis(std::mt19937& rng) {
  std::normal_distribution<double> g;
  Eigen::Vector3d a(g(rng), g(rng), g(rng));
  return a.normalized();
}

/// Rotation vectors (double) at the angles that matter: exactly 0, tiny, the series
/// thresholds on both sides, generic, and near pi.
std::vector<Eigen::Vector3d> testRotationVectors(std::mt19937& rng) {
  const double angles[] = {0.0,    1e-12, 1e-7,  1e-4,  0.999e-3, 1.001e-3, 0.02,
                           0.2499, 0.2501, 0.7,   1.5,   2.5,      3.0,      kPi - 1e-2,
                           kPi - 1e-4, kPi - 1e-6};
  std::vector<Eigen::Vector3d> rs;
  for (const double t : angles) rs.push_back(t * randomAxis(rng));
  std::uniform_real_distribution<double> u(0.0, kPi);
  for (int k = 0; k < 16; ++k) rs.push_back(u(rng) * randomAxis(rng));
  return rs;
}

template <typename T>
double tol() {
  return std::is_same_v<T, float> ? 2e-6 : 4e-15;
}

template <typename T>
gto::Vector<T, 3> toGto(const Eigen::Vector3d& v) {
  return fromEigen(Eigen::Matrix<T, 3, 1>(v.cast<T>()));
}

template <typename T>
void expectRodriguesMatchesEigen() {
  std::mt19937 rng(gto::test::kSeed);
  for (const Eigen::Vector3d& rd : testRotationVectors(rng)) {
    SCOPED_TRACE(::testing::Message() << "r = " << rd.transpose() << ", angle " << rd.norm());
    const gto::Vector<T, 3> r = toGto<T>(rd);
    const Eigen::Matrix<T, 3, 1> re = toEigen(r);  // the rounded input both sides see
    const double angle = re.template cast<double>().norm();
    const Eigen::Matrix3d ref =
        angle == 0.0 ? Eigen::Matrix3d::Identity()
                     : Eigen::AngleAxisd(angle, re.template cast<double>() / angle).toRotationMatrix();
    const gto::Matrix<T, 3, 3> m = gto::rotationMatrixFromVector(r);
    EXPECT_LT(maxRelDiff(toEigen(m).template cast<double>(), ref), tol<T>());
    // Back to the vector: equal to r, except at pi where -r is as good.
    const Eigen::Matrix<T, 3, 1> back = toEigen(gto::rotationVectorFromMatrix(m));
    if (angle < kPi - 1e-3) {
      // Near pi, recovering the angle from a rounded matrix loses digits: dt ~ eps / (pi - t).
      EXPECT_LT(maxRelDiff(back.template cast<double>(), re.template cast<double>()),
                4 * tol<T>() / std::min(1.0, 10 * (kPi - angle)));
    }
    EXPECT_LT(maxRelDiff(toEigen(gto::rotationMatrixFromVector(fromEigen(back))).template cast<double>(),
                         ref),
              4 * tol<T>());
    // Angle in [0, pi].
    EXPECT_LE(back.template cast<double>().norm(), kPi + 1e-6);
  }
}

TEST(Rotation, RodriguesMatchesEigenAngleAxisFloat) { expectRodriguesMatchesEigen<float>(); }
TEST(Rotation, RodriguesMatchesEigenAngleAxisDouble) { expectRodriguesMatchesEigen<double>(); }

TEST(Rotation, TinyAnglesKeepRelativeAccuracy) {
  // At 1e-7 rad the off-diagonal entries are ~1e-7: they must be right to the last digits,
  // and the vector must come back with its own relative accuracy (no acos of the trace).
  std::mt19937 rng(gto::test::kSeed + 5);
  for (const double t : {1e-7, 1e-10, 1e-15, 1e-30}) {
    const Eigen::Vector3d rd = t * randomAxis(rng);
    const gto::Matrix<double, 3, 3> m = gto::rotationMatrixFromVector(toGto<double>(rd));
    // R = I + a K + b r r^T - b t^2 I, so R21 = a x + b y z and R02 = a y + b x z; long
    // double closed forms are exact enough here (b's error only meets the t^2 term).
    const long double lt = t, a = std::sin(lt) / lt, h = std::sin(lt / 2) / lt;
    const long double b = 2 * h * h;  // (1 - cos t)/t^2 without cancellation
    EXPECT_NEAR(m(2, 1), static_cast<double>(a * rd.x() + b * rd.y() * rd.z()), 1e-15 * t);
    EXPECT_NEAR(m(0, 2), static_cast<double>(a * rd.y() + b * rd.x() * rd.z()), 1e-15 * t);
    const Eigen::Vector3d back = toEigen(gto::rotationVectorFromMatrix(m));
    EXPECT_LT((back - rd).norm(), 1e-15 * t) << t;
    const Eigen::Vector3f backf =
        toEigen(gto::rotationVectorFromMatrix(gto::rotationMatrixFromVector(toGto<float>(rd))));
    EXPECT_LT((backf.cast<double>() - rd).norm(), 1e-6 * t) << t;
  }
}

TEST(Rotation, AcceptsExpressions) {
  const gto::Vector<double, 3> a(0.1, -0.2, 0.3), b(0.05, 0.0, -0.1);
  const gto::Vector<double, 3> s = a + b;
  EXPECT_LT(maxRelDiff(toEigen(gto::rotationMatrixFromVector(a + b)),
                       toEigen(gto::rotationMatrixFromVector(s))), 1e-300);
}

template <typename T>
void expectQuaternionMatchesEigen() {
  std::mt19937 rng(gto::test::kSeed + 1);
  const std::vector<Eigen::Vector3d> rs = testRotationVectors(rng);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t k = 0; k < rs.size(); ++k) {
    SCOPED_TRACE(::testing::Message() << "r = " << rs[k].transpose());
    using EQ = Eigen::Quaternion<T>;
    const gto::Vector<T, 3> r1 = toGto<T>(rs[k]), r2 = toGto<T>(rs[(k * 7 + 3) % rs.size()]);
    const double a1 = toEigen(r1).template cast<double>().norm();
    const double a2 = toEigen(r2).template cast<double>().norm();
    auto eigenQ = [](const gto::Vector<T, 3>& r, double a) {
      const Eigen::Vector3d rd = toEigen(r).template cast<double>();
      return a == 0.0 ? EQ::Identity()
                      : EQ(Eigen::Quaterniond(Eigen::AngleAxisd(a, rd / a)).template cast<T>());
    };
    const EQ e1 = eigenQ(r1, a1), e2 = eigenQ(r2, a2);
    const auto q1 = gto::Quaternion<T>::fromRotationVector(r1);
    const auto q2 = gto::Quaternion<T>::fromRotationVector(r2);
    auto expectSame = [](const gto::Quaternion<T>& q, const EQ& e, double t) {
      EXPECT_NEAR(q.w(), e.w(), t);
      EXPECT_NEAR(q.x(), e.x(), t);
      EXPECT_NEAR(q.y(), e.y(), t);
      EXPECT_NEAR(q.z(), e.z(), t);
    };
    expectSame(q1, e1, tol<T>());
    expectSame(q1 * q2, e1 * e2, 2 * tol<T>());
    const gto::Quaternion<T> c1 = q1.conjugate();
    EXPECT_TRUE(c1.w() == q1.w() && c1.x() == -q1.x() && c1.y() == -q1.y() && c1.z() == -q1.z());
    EXPECT_NEAR(q1.norm(), T(1), tol<T>());
    const gto::Vector<T, 3> p = gto::test::randomMatrix<T, 3, 1>(rng);
    EXPECT_LT(maxRelDiff(toEigen(q1.rotate(p)), e1 * toEigen(p)), 4 * tol<T>());
    EXPECT_LT(maxRelDiff(toEigen(q1.toRotationMatrix()), e1.toRotationMatrix()), 2 * tol<T>());
    EXPECT_LT(maxRelDiff(toEigen(q1.toRotationMatrix()), toEigen(gto::rotationMatrixFromVector(r1))),
              4 * tol<T>());
    // Composition: R(q1 q2) = R(q1) R(q2).
    EXPECT_LT(maxRelDiff(toEigen((q1 * q2).toRotationMatrix()),
                         toEigen(q1.toRotationMatrix()) * toEigen(q2.toRotationMatrix())),
              8 * tol<T>());
    // From a matrix: Eigen's up to sign; ours has w >= 0.
    const gto::Matrix<T, 3, 3> m = q1.toRotationMatrix();
    const auto qm = gto::Quaternion<T>::fromRotationMatrix(m);
    const EQ em(toEigen(m));
    const T s = em.w() < 0 ? T(-1) : T(1);
    EXPECT_GE(qm.w(), T(0));
    expectSame(qm, EQ(s * em.w(), s * em.x(), s * em.y(), s * em.z()), 4 * tol<T>());
    // Back to the rotation vector.
    if (a1 < kPi - 1e-3) {
      EXPECT_LT(maxRelDiff(toEigen(q1.toRotationVector()), toEigen(r1)), 8 * tol<T>());
    }
    // -q is the same rotation: same (angle <= pi) rotation vector.
    const gto::Quaternion<T> neg(-q1.w(), -q1.vec());
    EXPECT_LT(maxRelDiff(toEigen(neg.toRotationVector()), toEigen(q1.toRotationVector())), 0.0 + 1e-300);
    // normalize() / normalized(): Eigen's, and scale-free rotation vector.
    const T scale = T(2.5 + u(rng));
    gto::Quaternion<T> big(scale * q1.w(), scale * q1.vec());
    const EQ ebig(scale * e1.w(), scale * e1.x(), scale * e1.y(), scale * e1.z());
    expectSame(big.normalized(), ebig.normalized(), 4 * tol<T>());
    if (a1 < kPi - 1e-3) {
      EXPECT_LT(maxRelDiff(toEigen(big.toRotationVector()), toEigen(r1)), 8 * tol<T>());
    }
    big.normalize();
    EXPECT_NEAR(big.norm(), T(1), 2 * tol<T>());
  }
}

TEST(Quaternion, MatchesEigenQuaternionFloat) { expectQuaternionMatchesEigen<float>(); }
TEST(Quaternion, MatchesEigenQuaternionDouble) { expectQuaternionMatchesEigen<double>(); }

TEST(Quaternion, FromMatrixIsAccurateNearPi) {
  // At pi - 1e-9 the trace is ~ -1: acos-based extraction would lose half the digits.
  std::mt19937 rng(gto::test::kSeed + 6);
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d axis = randomAxis(rng);
    const double t = kPi - 1e-9;
    const Eigen::Matrix3d m = Eigen::AngleAxisd(t, axis).toRotationMatrix();
    const Eigen::Vector3d r = toEigen(gto::rotationVectorFromMatrix(fromEigen(m)));
    EXPECT_NEAR(r.norm(), t, 1e-14);
    EXPECT_LT((r.normalized() - axis).norm(), 1e-14);
  }
}

// ---- Kinematics matrices ---------------------------------------------------------------

/// vee of the skew part of W: (W21 - W12, W02 - W20, W10 - W01) / 2.
Eigen::Vector3d vee(const Eigen::Matrix3d& w) {
  return 0.5 * Eigen::Vector3d(w(2, 1) - w(1, 2), w(0, 2) - w(2, 0), w(1, 0) - w(0, 1));
}

Eigen::Matrix3d rotationOf(const Eigen::Vector3d& r) {
  return toEigen(gto::rotationMatrixFromVector(fromEigen(r)));
}

TEST(RotationKinematics, BodyRateMatchesFiniteDifferences) {
  // r(t) = r0 + t rdot; [omega]x = R^T dR/dt (body frame), dR/dt by central differences.
  std::mt19937 rng(gto::test::kSeed + 2);
  const double h = 1e-5;
  for (const Eigen::Vector3d& r0 : testRotationVectors(rng)) {
    SCOPED_TRACE(::testing::Message() << "r0 = " << r0.transpose() << ", angle " << r0.norm());
    const Eigen::Vector3d rdot = randomAxis(rng);
    const Eigen::Matrix3d rDot = (rotationOf(r0 + h * rdot) - rotationOf(r0 - h * rdot)) / (2 * h);
    const Eigen::Matrix3d r = rotationOf(r0);
    const Eigen::Matrix3d w = r.transpose() * rDot;
    EXPECT_LT((w + w.transpose()).norm(), 1e-9) << "R^T dR/dt must be skew";
    const Eigen::Vector3d omega = vee(w);
    const Eigen::Matrix3d g = toEigen(gto::rotationVectorRateToBodyRate(fromEigen(r0)));
    EXPECT_LT((g * rdot - omega).norm(), 1e-9);
    // The world-frame rate, dR/dt R^T, is G^T rdot (documented in rotation.h).
    EXPECT_LT((g.transpose() * rdot - vee(rDot * r.transpose())).norm(), 1e-9);
    // The inverse maps omega back to rdot.
    const Eigen::Matrix3d gInv = toEigen(gto::bodyRateToRotationVectorRate(fromEigen(r0)));
    EXPECT_LT((gInv * omega - rdot).norm(), 1e-8);
  }
}

template <typename T>
void expectInverseIsInverse() {
  std::mt19937 rng(gto::test::kSeed + 3);
  for (const Eigen::Vector3d& rd : testRotationVectors(rng)) {
    SCOPED_TRACE(::testing::Message() << "angle " << rd.norm());
    const gto::Vector<T, 3> r = toGto<T>(rd);
    const Eigen::Matrix<T, 3, 3> g = toEigen(gto::rotationVectorRateToBodyRate(r));
    const Eigen::Matrix<T, 3, 3> gInv = toEigen(gto::bodyRateToRotationVectorRate(r));
    // |G^-1| grows like 1 / (2 pi - t) but is ~1.3 at pi: the product is I to a few eps.
    EXPECT_LT(maxRelDiff(g * gInv, Eigen::Matrix<T, 3, 3>::Identity()), 8 * tol<T>());
    EXPECT_LT(maxRelDiff(gInv * g, Eigen::Matrix<T, 3, 3>::Identity()), 8 * tol<T>());
    // Float against double: the float matrices are the double ones, rounded.
    const Eigen::Matrix3d gd = toEigen(gto::rotationVectorRateToBodyRate(toGto<double>(rd)));
    const Eigen::Matrix3d gInvD = toEigen(gto::bodyRateToRotationVectorRate(toGto<double>(rd)));
    EXPECT_LT(maxRelDiff(g.template cast<double>(), gd), 4 * tol<T>());
    EXPECT_LT(maxRelDiff(gInv.template cast<double>(), gInvD), 4 * tol<T>());
  }
}

TEST(RotationKinematics, InverseTimesMatrixIsIdentityFloat) { expectInverseIsInverse<float>(); }
TEST(RotationKinematics, InverseTimesMatrixIsIdentityDouble) { expectInverseIsInverse<double>(); }

TEST(RotationKinematics, SmoothThroughTheSeriesThresholds) {
  // A wrong series coefficient would be a jump at the switch (1e-3 and 0.25 rad): the
  // difference across it, t(1 - d) -> t(1 + d), must equal the next one on the same side,
  // t(1 + d) -> t(1 + 3d), up to rounding (the second-order change is ~d^2).
  const Eigen::Vector3d axis = Eigen::Vector3d(1, -2, 2) / 3;
  const double d = 1e-9;
  auto expectNoJump = [&](auto f, double t, const char* what) {
    const Eigen::Matrix3d lo = toEigen(f(fromEigen(Eigen::Vector3d(t * (1 - d) * axis))));
    const Eigen::Matrix3d mid = toEigen(f(fromEigen(Eigen::Vector3d(t * (1 + d) * axis))));
    const Eigen::Matrix3d hi = toEigen(f(fromEigen(Eigen::Vector3d(t * (1 + 3 * d) * axis))));
    EXPECT_LT(((mid - lo) - (hi - mid)).cwiseAbs().maxCoeff(), 1e-15) << what << " at " << t;
  };
  for (const double t : {1e-3, 0.25}) {
    expectNoJump([](const gto::Vector<double, 3>& r) { return gto::rotationVectorRateToBodyRate(r); }, t, "G");
    expectNoJump([](const gto::Vector<double, 3>& r) { return gto::bodyRateToRotationVectorRate(r); }, t, "G^-1");
    expectNoJump([](const gto::Vector<double, 3>& r) { return gto::rotationMatrixFromVector(r); }, t, "R");
    expectNoJump([](const gto::Vector<double, 3>& r) {
      return gto::Quaternion<double>::fromRotationVector(r).toRotationMatrix(); }, t, "R(q)");
  }
}

}  // namespace
