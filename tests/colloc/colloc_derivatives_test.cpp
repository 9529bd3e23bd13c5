// The interval's Jacobian and multiplier-weighted Hessian against central finite
// differences of the defects, at seeded random points (never zeros), float and double.
#include "gto/colloc/dubins_interval.h"
#include "gto/colloc/dubins_block_solver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

namespace {

using gto::DubinsIntervalEval;
using gto::kDubinsLocalVars;

template <typename T>
gto::Vector<T, kDubinsLocalVars> randomPoint(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> pos(-5.0, 5.0), ang(-7.0, 7.0), rate(-1.0, 1.0), h(0.01, 0.8);
  gto::Vector<T, kDubinsLocalVars> z;
  z[0] = T(pos(rng));
  z[1] = T(pos(rng));
  z[2] = T(ang(rng));
  z[3] = T(rate(rng));
  z[4] = T(pos(rng));
  z[5] = T(pos(rng));
  z[6] = T(ang(rng));
  z[7] = T(rate(rng));
  z[8] = T(h(rng));
  return z;
}

gto::Vector<double, 3> defects(const gto::Vector<double, kDubinsLocalVars>& z) {
  DubinsIntervalEval<double> ev;
  gto::dubinsInterval(z, static_cast<const gto::Vector<double, 3>*>(nullptr), ev);
  return ev.c;
}

TEST(DubinsInterval, JacobianMatchesFiniteDifferences) {
  std::mt19937_64 rng(20261213);
  for (int trial = 0; trial < 200; ++trial) {
    const auto z = randomPoint<double>(rng);
    DubinsIntervalEval<double> ev;
    gto::dubinsInterval(z, static_cast<const gto::Vector<double, 3>*>(nullptr), ev);
    for (int k = 0; k < kDubinsLocalVars; ++k) {
      const double step = 1e-6;
      auto zp = z, zm = z;
      zp[k] += step;
      zm[k] -= step;
      const gto::Vector<double, 3> fd = (defects(zp) - defects(zm)) / (2 * step);
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(ev.jac(i, k), fd[i], 1e-8) << "trial " << trial << " d c" << i << "/dz" << k;
    }
  }
}

TEST(DubinsInterval, HessianMatchesFiniteDifferencesOfTheJacobian) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> mult(-3.0, 3.0);
  for (int trial = 0; trial < 200; ++trial) {
    const auto z = randomPoint<double>(rng);
    const gto::Vector<double, 3> lam(mult(rng), mult(rng), mult(rng));
    DubinsIntervalEval<double> ev;
    gto::dubinsInterval(z, &lam, ev);
    // The gradient of lam^T c is J^T lam; its derivative is the Hessian.
    auto grad = [&](const gto::Vector<double, kDubinsLocalVars>& q) {
      DubinsIntervalEval<double> e;
      gto::dubinsInterval(q, static_cast<const gto::Vector<double, 3>*>(nullptr), e);
      return gto::Vector<double, kDubinsLocalVars>(e.jac.transpose() * lam);
    };
    for (int k = 0; k < kDubinsLocalVars; ++k) {
      const double step = 1e-6;
      auto zp = z, zm = z;
      zp[k] += step;
      zm[k] -= step;
      const gto::Vector<double, kDubinsLocalVars> fd = (grad(zp) - grad(zm)) / (2 * step);
      for (int i = 0; i < kDubinsLocalVars; ++i)
        EXPECT_NEAR(ev.hess(i, k), fd[i], 1e-7) << "trial " << trial << " H(" << i << "," << k << ")";
    }
    for (int i = 0; i < kDubinsLocalVars; ++i)
      for (int k = 0; k < kDubinsLocalVars; ++k) EXPECT_EQ(ev.hess(i, k), ev.hess(k, i));
  }
}

TEST(DubinsInterval, FloatAgreesWithDouble) {
  std::mt19937_64 rng(99);
  for (int trial = 0; trial < 100; ++trial) {
    const auto zd = randomPoint<double>(rng);
    gto::Vector<float, kDubinsLocalVars> zf;
    for (int k = 0; k < kDubinsLocalVars; ++k) zf[k] = float(zd[k]);
    const gto::Vector<double, 3> ld(0.5, -1.5, 2.0);
    const gto::Vector<float, 3> lf(0.5f, -1.5f, 2.0f);
    DubinsIntervalEval<double> ed;
    DubinsIntervalEval<float> ef;
    // Evaluate double at the float-rounded point so only arithmetic differs.
    gto::Vector<double, kDubinsLocalVars> zr;
    for (int k = 0; k < kDubinsLocalVars; ++k) zr[k] = double(zf[k]);
    gto::dubinsInterval(zr, &ld, ed);
    gto::dubinsInterval(zf, &lf, ef);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(ef.c[i], ed.c[i], 1e-5);
    for (int i = 0; i < 3 * kDubinsLocalVars; ++i) EXPECT_NEAR(ef.jac[i], ed.jac[i], 1e-5);
    for (int i = 0; i < kDubinsLocalVars * kDubinsLocalVars; ++i) EXPECT_NEAR(ef.hess[i], ed.hess[i], 2e-5);
  }
}

// The defect is zero on an exact arc: a constant-turn-rate motion sampled at both ends
// satisfies the midpoint defect up to the Hermite spline's O(h^4) error.
TEST(DubinsInterval, DefectVanishesOnExactMotionAsHShrinks) {
  const double u = 0.7, th0 = 0.3;
  double prev = 0;
  for (double h : {0.4, 0.2, 0.1}) {
    gto::Vector<double, kDubinsLocalVars> z;
    const double th1 = th0 + u * h;
    z[0] = 1.0;
    z[1] = -2.0;
    z[2] = th0;
    z[3] = u;
    z[4] = 1.0 + (std::sin(th1) - std::sin(th0)) / u;
    z[5] = -2.0 - (std::cos(th1) - std::cos(th0)) / u;
    z[6] = th1;
    z[7] = u;
    z[8] = h;
    const auto c = defects(z);
    EXPECT_NEAR(c[2], 0.0, 1e-15);
    const double err = std::hypot(c[0], c[1]);
    if (prev > 0) {
      EXPECT_LT(err, prev / 20) << "h = " << h;  // O(h^5) for the h-scaled defect
    }
    prev = err;
  }
}

}  // namespace

namespace {

TEST(DubinsIntervalCost, GradientAndHessianMatchFiniteDifferences) {
  std::mt19937_64 rng(31);
  for (bool chord : {false, true}) {
    for (int trial = 0; trial < 100; ++trial) {
      const auto z = randomPoint<double>(rng);
      gto::DubinsCostEval<double> ev;
      gto::dubinsIntervalCost(chord, z, true, ev);
      auto eval = [&](const gto::Vector<double, kDubinsLocalVars>& q) {
        gto::DubinsCostEval<double> e;
        gto::dubinsIntervalCost(chord, q, false, e);
        return e;
      };
      for (int k = 0; k < kDubinsLocalVars; ++k) {
        const double step = 1e-6;
        auto zp = z, zm = z;
        zp[k] += step;
        zm[k] -= step;
        const auto ep = eval(zp), em = eval(zm);
        EXPECT_NEAR(ev.grad[k], (ep.f - em.f) / (2 * step), 1e-8) << "chord " << chord << " k " << k;
        for (int i = 0; i < kDubinsLocalVars; ++i)
          EXPECT_NEAR(ev.hess(i, k), (ep.grad[i] - em.grad[i]) / (2 * step), 1e-6) << "H(" << i << "," << k << ")";
      }
    }
  }
}

// The block solver stores only the Jacobian's point-dependent entries and the upper
// triangle of the knot blocks of the Hessian: both must give back exactly what
// dubinsInterval computed, at random points, in both precisions, with a scaled h column.
template <typename T>
void checkCompactStorage(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> mult(-3.0, 3.0), scale(0.2, 1.8);
  for (int trial = 0; trial < 300; ++trial) {
    const auto z = randomPoint<T>(rng);
    const gto::Vector<T, 3> lam(T(mult(rng)), T(mult(rng)), T(mult(rng)));
    DubinsIntervalEval<T> ev;
    gto::dubinsInterval(z, &lam, ev);
    const T sj = T(scale(rng));
    for (int r = 0; r < 3; ++r) ev.jac(r, 8) *= sj;
    const auto back = gto::DubinsJacobianVarying<T>::pack(ev.jac).full();
    for (int i = 0; i < 3 * kDubinsLocalVars; ++i) ASSERT_EQ(back[i], ev.jac[i]) << "trial " << trial << " entry " << i;
    for (bool chord : {false, true}) {
      auto hess = ev.hess;
      if (chord) {
        gto::DubinsCostEval<T> ce;
        gto::dubinsIntervalCost(true, z, true, ce);
        hess = hess + ce.hess;
      }
      const auto a = gto::DubinsSym4<T>::template upperOf<0>(hess);
      const auto b = gto::DubinsSym4<T>::template upperOf<4>(hess);
      for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) {
          ASSERT_EQ(a.at(r, c), hess(r, c)) << "trial " << trial << " (" << r << "," << c << ")";
          ASSERT_EQ(b.at(r, c), hess(4 + r, 4 + c)) << "trial " << trial << " (" << r << "," << c << ")";
        }
      }
    }
  }
}

TEST(DubinsInterval, CompactJacobianAndSymmetricBlocksAreExact) {
  checkCompactStorage<double>(41);
  checkCompactStorage<float>(43);
}

}  // namespace
