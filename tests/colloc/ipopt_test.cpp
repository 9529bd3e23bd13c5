// Ipopt as the cross-check of our interior-point solver: the same NLP from the same initial
// point reaches the same optimum (start by start), the Ipopt backend agrees with the serial
// backend through the batch interface, and bad input / float precision behave as specified.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <stdexcept>
#include <vector>

#include "gto/colloc/backend.h"
#include "gto/colloc/dubins_edge.h"
#include "gto/colloc/dubins_interval.h"
#include "gto/colloc/ipopt_backend.h"
#include "colloc/test_pairs.h"

namespace {

using gto::EdgeQuery;
using gto::EdgeStatus;
using gto::test::randomPairs;

double relDiff(double a, double b) { return std::abs(a - b) / std::max(std::abs(a), std::abs(b)); }

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * double(v.size() - 1) + 0.5)];
}

/// CPU seconds of the calling thread (the machine may be shared; wall time would mislead).
double cpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

/// First-order optimality of a primal-dual point of the NLP, computed here from
/// dubinsInterval and dubinsIntervalCost (the NLP's definition), not by either solver.
struct Kkt {
  double primal = 0, dual = 0, compl_ = 0;
};

Kkt kktResidual(const gto::DubinsNlp<double>& nlp, const gto::DubinsPoint<double>& x) {
  const int n = nlp.n;
  std::vector<gto::Vector<double, 4>> g(n + 1, gto::Vector<double, 4>::zero());
  double gh = 0;
  Kkt k;
  for (int j = 0; j < n; ++j) {
    gto::Vector<double, gto::kDubinsLocalVars> z;
    for (int i = 0; i < 4; ++i) {
      z[i] = x.w[j][i];
      z[4 + i] = x.w[j + 1][i];
    }
    const double sj = nlp.scale.empty() ? 1.0 : nlp.scale[j];  // interval j lasts sj h
    z[8] = sj * x.h;
    gto::DubinsCostEval<double> ce;
    gto::dubinsIntervalCost(nlp.cost == gto::CostKind::kChordLength, z, false, ce);
    for (int i = 0; i < 4; ++i) {
      g[j][i] += ce.grad[i];
      g[j + 1][i] += ce.grad[4 + i];
    }
    gh += sj * ce.grad[8];
    gto::DubinsIntervalEval<double> ev;
    gto::dubinsInterval(z, static_cast<const gto::Vector<double, 3>*>(nullptr), ev);
    for (int r = 0; r < 3; ++r) {
      k.primal = std::max(k.primal, std::abs(ev.c[r]));
      for (int i = 0; i < 4; ++i) {
        g[j][i] += ev.jac(r, i) * x.lam[j][r];
        g[j + 1][i] += ev.jac(r, 4 + i) * x.lam[j][r];
      }
      gh += sj * ev.jac(r, 8) * x.lam[j][r];
    }
  }
  k.dual = std::abs(gh - x.zh);
  k.compl_ = std::abs((x.h - nlp.hMin) * x.zh);
  for (int kn = 0; kn <= n; ++kn) {
    for (int i = 0; i < 3; ++i)
      if (kn != 0 && kn != n) k.dual = std::max(k.dual, std::abs(g[kn][i]));
    const double u = x.w[kn][3];
    k.dual = std::max(k.dual, std::abs(g[kn][3] - x.zl[kn] + x.zu[kn]));
    k.compl_ = std::max({k.compl_, std::abs((u + 1) * x.zl[kn]), std::abs((1 - u) * x.zu[kn])});
  }
  return k;
}

/// What a start-by-start comparison found.
struct Agreement {
  int pairs = 0, starts = 0, oursConv = 0, ipoptConv = 0, bothConv = 0, agree = 0, pairsAgreeing = 0,
      ipoptLower = 0;
};

/// Solves every start of every pair (buildEdgeStart) with our solver and with Ipopt from
/// the identical initial point; checks each converged point's KKT residual; prints the
/// counts, the distribution of objective differences, iterations and CPU times.
Agreement compareStarts(const std::vector<EdgeQuery>& qs, const gto::DubinsCar& car, const gto::SolveOptions& opt,
                        const char* label) {
  const std::vector<gto::DubinsCar> cars{car};
  gto::DubinsIpSolver<double> ours(opt);
  gto::IpoptBackend ipopt;
  Agreement r;
  r.pairs = static_cast<int>(qs.size());
  std::vector<double> diffs, itOurs, itIpopt;
  double tOurs = 0, tIpopt = 0;
  for (int p = 0; p < r.pairs; ++p) {
    const EdgeQuery& q = qs[p];
    EXPECT_TRUE(gto::checkEdgeQuery(q, cars).empty());
    bool pairAgrees = false;
    for (int s = 0; s < gto::edgeStartCount(q, opt); ++s) {
      gto::DubinsNlp<double> nlp;
      gto::DubinsPoint<double> x0;
      gto::buildEdgeStart(q, car, opt, s, &nlp, &x0);
      gto::DubinsPoint<double> xa = x0, xb = x0;
      const double t0 = cpuSeconds();
      const gto::DubinsSolveReport a = ours.solve(nlp, xa);
      const double t1 = cpuSeconds();
      const gto::DubinsSolveReport b = ipopt.solveStart(nlp, xb, opt);
      tIpopt += cpuSeconds() - t1;
      tOurs += t1 - t0;
      ++r.starts;
      const bool ca = a.status == EdgeStatus::kConverged, cb = b.status == EdgeStatus::kConverged;
      r.oursConv += ca;
      r.ipoptConv += cb;
      for (const auto* pt : {ca ? &xa : nullptr, cb ? &xb : nullptr}) {
        if (pt == nullptr) continue;
        const Kkt k = kktResidual(nlp, *pt);
        const char* who = pt == &xa ? "ours" : "Ipopt";
        EXPECT_LE(k.primal, 1.001 * opt.primalTol) << who << " pair " << p << " start " << s;
        EXPECT_LE(k.dual, 1.001 * opt.dualTol) << who << " pair " << p << " start " << s;
        EXPECT_LE(k.compl_, 1.001 * opt.complTol) << who << " pair " << p << " start " << s;
      }
      if (ca) itOurs.push_back(a.iterations);
      if (cb) itIpopt.push_back(b.iterations);
      if (ca != cb)
        std::printf("  pair %3d start %d: only %s converged (ours: %s after %d it %s; Ipopt: %s after %d it %s)\n", p,
                    s, ca ? "ours" : "Ipopt", gto::edgeStatusName(a.status), a.iterations, a.message.c_str(),
                    gto::edgeStatusName(b.status), b.iterations, b.message.c_str());
      if (!(ca && cb)) continue;
      ++r.bothConv;
      const double d = relDiff(a.objective, b.objective);
      diffs.push_back(d);
      if (d <= 1e-6) {
        ++r.agree;
        pairAgrees = true;
      } else {
        r.ipoptLower += b.objective < a.objective;
        std::printf("  pair %3d start %d: ours %.9f (%2d it), Ipopt %.9f (%2d it): another local optimum\n", p, s,
                    a.objective, a.iterations, b.objective, b.iterations);
      }
    }
    r.pairsAgreeing += pairAgrees;
  }
  std::printf("Ipopt cross-check (%s), N = %d, %d pairs, %d starts: converged ours %d, Ipopt %d, both %d; "
              "objectives within 1e-6 relative: %d of %d; pairs with such a start: %d; "
              "other local optima: %d (Ipopt's lower in %d)\n",
              label, opt.intervals, r.pairs, r.starts, r.oursConv, r.ipoptConv, r.bothConv, r.agree, r.bothConv,
              r.pairsAgreeing, r.bothConv - r.agree, r.ipoptLower);
  std::printf("  relative difference of objectives, both converged: median %.1e, 90%% %.1e, 95%% %.1e, "
              "99%% %.1e, max %.1e\n",
              quantile(diffs, 0.5), quantile(diffs, 0.9), quantile(diffs, 0.95), quantile(diffs, 0.99),
              quantile(diffs, 1.0));
  std::printf("  iterations of converged starts, median (90%%): ours %.0f (%.0f), Ipopt %.0f (%.0f); "
              "CPU time per start, all starts: ours %.2f ms, Ipopt %.2f ms\n",
              quantile(itOurs, 0.5), quantile(itOurs, 0.9), quantile(itIpopt, 0.5), quantile(itIpopt, 0.9),
              1e3 * tOurs / r.starts, 1e3 * tIpopt / r.starts);
  return r;
}

// Start by start: where both converge they must reach the same optimum; where the
// objectives differ, both points must still be KKT points of the NLP (checked
// independently of either solver): different local optima of the same problem, not a
// mismatch of the problems or a false convergence.
TEST(Ipopt, SameStartSameOptimumAsOurSolver) {
  gto::SolveOptions opt;
  opt.intervals = 64;
#ifdef GTO_TEST_SANITIZE
  const int pairs = 21, needed = 20;  // memory and UB checks; the targets are the main build's
#else
  const int pairs = 105, needed = 100;
#endif
  const Agreement r = compareStarts(randomPairs(pairs, 20260311u, 1.0), {1.0, 1.0}, opt, "path length");
  EXPECT_GE(r.pairsAgreeing, needed);
  // Other local optima must stay the exception (measured: 23 of 702).
  EXPECT_GE(r.agree, r.bothConv * 9 / 10);
  // Wrong second derivatives leave the optima right but cost Ipopt convergence (measured:
  // 717 of 735 starts; 54% with the cost Hessian halved).
  EXPECT_GE(r.ipoptConv, r.starts * 9 / 10);
}

// The same for the chord-length cost on a graded mesh (interval durations 1 .. 4 .. 1):
// the cost's Hessian and the chain rule in h go through Ipopt's derivatives too.
TEST(Ipopt, SameOptimumWithChordCostOnAGradedMesh) {
  gto::SolveOptions opt;
  opt.intervals = 40;
  opt.cost = gto::CostKind::kChordLength;
  for (int j = 0; j < opt.intervals; ++j)
    opt.intervalFractions.push_back(1.0 + 3.0 * std::sin(M_PI * (j + 0.5) / opt.intervals));
  const Agreement r = compareStarts(randomPairs(12, 4242u, 1.0), {1.0, 1.0}, opt, "chord length, graded mesh");
  EXPECT_GE(r.pairsAgreeing, 11);
  EXPECT_GE(r.agree, r.bothConv * 9 / 10);  // measured: 81 of 84
  EXPECT_GE(r.ipoptConv, r.starts * 95 / 100);  // measured: all 84
}

// The Dubins warm start alone (mu0 = 1e-4, multipliers on the central path, in both solvers)
// at N of every kind for the cyclic reduction (odd, 2 mod 4, 0 mod 4, a multiple of 16, and
// large): the same optimum as Ipopt, an independent solver, and KKT points by the check above.
// Before the reduction's identity blocks, ours failed almost every edge at N = 18 and most at
// odd N in float.
TEST(Ipopt, WarmStartSameOptimumAtEveryKindOfN) {
  for (int n : {6, 9, 18, 32, 124}) {
    gto::SolveOptions opt;
    opt.intervals = n;
    opt.starts = 0;
    opt.dubinsWarmStart = true;
    const Agreement r = compareStarts(randomPairs(10, 5150u + unsigned(n), 2.0), {1.0, 1.0}, opt, "warm start");
    EXPECT_EQ(r.oursConv, r.starts) << "N = " << n;
    EXPECT_EQ(r.ipoptConv, r.starts) << "N = " << n;
    EXPECT_EQ(r.agree, r.bothConv) << "N = " << n;
  }
}

// The same check as ours (DubinsBlockSolver.RejectsAnUnusableInitialBarrierParameter).
TEST(Ipopt, RejectsAnUnusableInitialBarrierParameter) {
  gto::SolveOptions opt;
  opt.intervals = 12;
  gto::IpoptBackend ipopt;
  gto::DubinsNlp<double> nlp;
  gto::DubinsPoint<double> x;
  gto::buildEdgeStart(randomPairs(1, 7u, 2.0)[0], gto::DubinsCar{1.0, 1.0}, opt, 0, &nlp, &x);
  nlp.mu0 = 0.0;
  EXPECT_THROW(ipopt.solveStart(nlp, x, opt), std::invalid_argument);
}

// The batch interface: same statuses and, where converged, the same costs as the reference.
TEST(Ipopt, BackendAgreesWithSerialBackend) {
  const auto qs = randomPairs(30, 77u, 2.0);
  const std::vector<gto::DubinsCar> cars{{3.0, 2.0}};
  gto::SolveOptions opt;
  gto::IpoptBackend ipopt;
  EXPECT_STREQ(ipopt.name(), "ipopt");
  const auto ref = gto::CpuSerialBackend().solve(qs, cars, opt);
  const auto res = ipopt.solve(qs, cars, opt);
  ASSERT_EQ(res.size(), qs.size());
  int both = 0;
  for (std::size_t i = 0; i < qs.size(); ++i) {
    EXPECT_EQ(res[i].status, ref[i].status) << i << ": " << res[i].message;
    if (res[i].status != EdgeStatus::kConverged || ref[i].status != EdgeStatus::kConverged) continue;
    ++both;
    EXPECT_LE(relDiff(res[i].cost, ref[i].cost), 1e-6) << i << ": Ipopt " << res[i].cost << " ours " << ref[i].cost;
    EXPECT_NEAR(res[i].tf, ref[i].tf, 1e-6 * ref[i].tf) << i;
    EXPECT_LE(res[i].maxDefect, 2.0 * opt.primalTol) << i;  // physical units: rho = 2
    EXPECT_LE(res[i].maxBoundViolation, 1e-9) << i;
    EXPECT_EQ(res[i].trajectory.states.front(), qs[i].start) << i;
  }
  EXPECT_EQ(both, 30);
}

TEST(Ipopt, BadInputInABatchAndFloatPrecision) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto good = randomPairs(2, 5u, 1.0);
  std::vector<EdgeQuery> batch{good[0], good[0], good[1], good[1]};
  batch[1].goal[1] = nan;
  batch[3].car = 4;  // no such car
  const std::vector<gto::DubinsCar> cars{{1.0, 1.0}};
  gto::SolveOptions opt;
  opt.intervals = 16;
  opt.starts = 2;
  gto::IpoptBackend ipopt;
  const auto res = ipopt.solve(batch, cars, opt);
  ASSERT_EQ(res.size(), 4u);
  for (int i : {1, 3}) {
    EXPECT_EQ(res[i].status, EdgeStatus::kBadInput) << i;
    EXPECT_FALSE(res[i].message.empty()) << i;
  }
  const auto alone = ipopt.solve(std::vector<EdgeQuery>{good[0], good[1]}, cars, opt);
  for (auto [i, j] : {std::pair<int, int>{0, 0}, {2, 1}}) {
    EXPECT_EQ(res[i].status, EdgeStatus::kConverged) << i;
    EXPECT_EQ(res[i].cost, alone[j].cost) << i;  // deterministic, independent of neighbours
  }
  gto::SolveOptions fl = opt;
  fl.precision = gto::Precision::kFloat;
  EXPECT_THROW(ipopt.solve(good, cars, fl), std::invalid_argument);
  EXPECT_THROW(ipopt.solve(good, {}, opt), std::invalid_argument);
  gto::SolveOptions badN = opt;
  badN.intervals = 1;
  EXPECT_THROW(ipopt.solve(good, cars, badN), std::invalid_argument);
  EXPECT_TRUE(ipopt.solve({}, cars, opt).empty());
}

}  // namespace
