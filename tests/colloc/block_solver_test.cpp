// The phased solver's phases on the CPU block runner: the kernel's algorithm checked on
// every commit without a GPU. Items of one phase must not depend on each other (else the
// GPU races): running the threads of every phase in reverse order must change nothing, bit
// for bit. The thread count only reorders the reductions: same statuses, same optimum.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <utility>
#include <vector>

#include "colloc/test_pairs.h"
#include "gto/colloc/dubins_block_solver.h"
#include "gto/colloc/dubins_edge.h"
#include "gto/colloc/dubins_solver.h"

namespace gto {

/// Runs one Newton system of a solver through its phases: assembly at the start point,
/// cyclic reduction, the block solve; returns the residual against the assembled blocks.
template <typename Solver>
struct DubinsBlockSolverProbe {
  /// max |A x - r| / (max |A| max |x| + max |r|) over both right-hand sides, A the assembled
  /// block tridiagonal part (diagonal blocks P_k, couplings L_k and L_k^T); -1 if factor() fails.
  static double kktResidual(Solver& s, double h0, double mu) {
    using T = typename Solver::BVec::Scalar;
    s.h_ = T(h0);
    s.initialize();
    s.h88_ = s.evaluate(s.wk_.w, true);
    s.gh_ = s.gradient(s.wk_.lam, true);
    s.assemble(T(mu), T(0), T(0), false);
    const int n = s.n_, pad = s.pad();
    std::vector<typename Solver::Block> a(n + 1);
    std::vector<typename Solver::Coupling> l(n + 1);
    std::vector<gto::Matrix<T, Solver::kB, 2>> r(n + 1);
    for (int k = 0; k <= n; ++k) {
      a[k] = s.wk_.P[k + pad].storage();
      l[k] = s.wk_.L[k + pad];
      r[k] = s.wk_.r[k + pad];
    }
    if (!s.factor()) return -1.0;
    s.solveBlocks();
    double res = 0, aMax = 0, xMax = 0, rMax = 0;
    for (int k = 0; k <= n; ++k) {
      for (int c = 0; c < 2; ++c) {
        const auto x = Solver::colAt(s.wk_.r[k + pad], c);
        auto y = Solver::BVec::zero();
        for (int i = 0; i < Solver::kB; ++i)
          for (int j = 0; j < Solver::kB; ++j) y[i] += a[k](i, j) * x[j];
        if (k > 0) y = y + Solver::couplingTimes(l[k], Solver::colAt(s.wk_.r[k - 1 + pad], c));
        if (k < n) y = y + Solver::couplingTransposeTimes(l[k + 1], Solver::colAt(s.wk_.r[k + 1 + pad], c));
        for (int i = 0; i < Solver::kB; ++i) {
          res = std::max(res, std::abs(double(y[i] - r[k](i, c))));
          rMax = std::max(rMax, std::abs(double(r[k](i, c))));
          xMax = std::max(xMax, std::abs(double(x[i])));
          for (int j = 0; j < Solver::kB; ++j) aMax = std::max(aMax, std::abs(double(a[k](i, j))));
          if (i < Solver::kC)
            for (int j = 0; j < Solver::kB; ++j) aMax = std::max(aMax, std::abs(double(l[k](j, i))));
        }
      }
    }
    return res / (aMax * xMax + rMax);
  }

  /// The assembled blocks (every position's P storage, L and r), as bytes.
  static std::vector<unsigned char> assembledBytes(const Solver& s) {
    std::vector<unsigned char> out;
    auto put = [&](const auto& v) {
      const auto* b = reinterpret_cast<const unsigned char*>(&v);
      out.insert(out.end(), b, b + sizeof(v));
    };
    for (int i = 0; i <= s.positions(); ++i) {
      put(s.wk_.P[i].packedLu());
      put(s.wk_.L[i]);
      put(s.wk_.r[i]);
    }
    return out;
  }

  /// A failed regularization attempt and the next one, at the start point: the assembly of
  /// attempt 0, then the same system after a factorization and a step (which overwrite what
  /// shares bytes with them), assembled again as is (`stale`) and as attempt 1 does (`retry`).
  struct Assemblies {
    std::vector<unsigned char> first, stale, retry;
  };
  static Assemblies retryAssemblies(Solver& s, double h0, double mu) {
    using T = typename Solver::BVec::Scalar;
    s.h_ = T(h0);
    s.initialize();
    s.h88_ = s.evaluate(s.wk_.w, true);
    s.gh_ = s.gradient(s.wk_.lam, true);
    Assemblies a;
    s.assembleAttempt(0, T(mu), T(0), T(0));
    a.first = assembledBytes(s);
    if (s.factor()) s.solveStep(s.wk_.dw, s.wk_.dl, T(mu), false);
    s.assemble(T(mu), T(0), T(0), false);
    a.stale = assembledBytes(s);
    s.factor();
    s.assembleAttempt(1, T(mu), T(0), T(0));
    a.retry = assembledBytes(s);
    return a;
  }
};

}  // namespace gto

namespace {

using gto::EdgeQuery;
using gto::EdgeResult;

/// `bytes` of zeros in buf from a 16-byte boundary (the alignment the layout assumes).
unsigned char* alignedWorkspace(std::vector<unsigned char>& buf, std::size_t bytes) {
  buf.assign(bytes + 16, 0);
  return buf.data() + (16 - reinterpret_cast<std::uintptr_t>(buf.data()) % 16) % 16;
}

/// Solves every pair with a solver of the given thread count and order.
template <typename T>
std::vector<EdgeResult> solveAll(const std::vector<EdgeQuery>& qs, const gto::SolveOptions& opt, int threads,
                                 bool reversed, int filterCap = 0) {
  const std::vector<gto::DubinsCar> cars{{1.5, 2.0}};
  gto::DubinsIpSolver<T> solver(opt, threads, reversed, filterCap);
  std::vector<EdgeResult> out;
  for (const auto& q : qs) out.push_back(gto::solveDubinsEdge<T>(q, cars, opt, solver));
  return out;
}

void expectIdentical(const EdgeResult& a, const EdgeResult& b, const char* what) {
  ASSERT_EQ(a.status, b.status) << what;
  EXPECT_EQ(a.iterations, b.iterations) << what;
  EXPECT_EQ(a.totalIterations, b.totalIterations) << what;
  EXPECT_EQ(a.cost, b.cost) << what;
  EXPECT_EQ(a.tf, b.tf) << what;
  ASSERT_EQ(a.trajectory.states.size(), b.trajectory.states.size());
  for (std::size_t k = 0; k < a.trajectory.states.size(); ++k) {
    EXPECT_EQ(a.trajectory.states[k], b.trajectory.states[k]) << what << " knot " << k;
    EXPECT_EQ(a.trajectory.controls[k], b.trajectory.controls[k]) << what << " knot " << k;
  }
}

// N below, at and above the thread count (dubinsBlockThreads: 32 for N <= 63, 160 for
// N = 301 with 302 knots, 256 for N = 700: about three knots a thread), odd and even, the
// cyclic reduction's odd block counts included.
TEST(DubinsBlockSolver, ReversedThreadOrderIsBitIdentical) {
  const auto qs = gto::test::randomPairs(6, 515u, 2.0);
  for (int n : {2, 3, 5, 33, 64, 301, 700}) {
    gto::SolveOptions opt;
    opt.intervals = n;
    opt.starts = n > 300 ? 2 : 7;
    const auto fwd = solveAll<double>(qs, opt, 0, false);
    const auto rev = solveAll<double>(qs, opt, 0, true);
    for (std::size_t i = 0; i < qs.size(); ++i) expectIdentical(fwd[i], rev[i], "double");
    if (n > 64) continue;
    opt.precision = gto::Precision::kFloat;
    const auto fwdF = solveAll<float>(qs, opt, 0, false);
    const auto revF = solveAll<float>(qs, opt, 0, true);
    for (std::size_t i = 0; i < qs.size(); ++i) expectIdentical(fwdF[i], revF[i], "float");
  }
}

// A filter that fills up (capacity min(maxIterations, 64) by default; 2 here) drops its
// oldest entry: thread 0's write between barriers. The result must not depend on the order,
// and the solver must still converge (a small filter only weakens the line search). With
// these pairs the shift runs 215 times (counted once with an instrumented copy of the
// solver); the final points happen to match the default capacity's.
TEST(DubinsBlockSolver, FullFilterDropsOldestEntry) {
  EXPECT_EQ(gto::dubinsBlockOptions<double>(gto::SolveOptions()).filterCap, gto::kDubinsFilterCap);
  const auto qs = gto::test::randomPairs(10, 2024u, 2.0);
  gto::SolveOptions opt;
  opt.intervals = 17;
  const auto fwd = solveAll<double>(qs, opt, 0, false, 2);
  const auto rev = solveAll<double>(qs, opt, 0, true, 2);
  for (std::size_t i = 0; i < qs.size(); ++i) {
    expectIdentical(fwd[i], rev[i], "filter cap 2");
    EXPECT_EQ(fwd[i].status, gto::EdgeStatus::kConverged) << i;
  }
}

TEST(DubinsBlockSolver, ThreadCountOnlyReordersReductions) {
  const auto qs = gto::test::randomPairs(12, 99u, 2.0);
  gto::SolveOptions opt;
  opt.intervals = 41;
  const auto ref = solveAll<double>(qs, opt, 32, false);
  for (int threads : {1, 7, 96, 256}) {
    const auto res = solveAll<double>(qs, opt, threads, false);
    for (std::size_t i = 0; i < qs.size(); ++i) {
      ASSERT_EQ(res[i].status, ref[i].status) << "threads " << threads << " pair " << i;
      EXPECT_NEAR(res[i].cost, ref[i].cost, 1e-9 * ref[i].cost) << "threads " << threads << " pair " << i;
    }
  }
}

// The workspace layout of precision T: every array 16-byte aligned, disjoint, inside the
// reported size; the overlays only over arrays that are dead while they are used.
template <typename T>
void checkWorkspaceLayout() {
  using Work = gto::DubinsBlockWork<T>;
  for (int n : {2, 31, 32, 1024, 4096}) {
    const int threads = gto::dubinsBlockThreads(n);
    EXPECT_GE(threads, 32);
    EXPECT_LE(threads, 256);
    EXPECT_EQ(threads % 32, 0);
    const std::size_t bytes = Work::layout(nullptr, n, threads, 64, nullptr);
    std::vector<unsigned char> buf;
    unsigned char* base = alignedWorkspace(buf, bytes);
    Work w;
    EXPECT_EQ(Work::layout(base, n, threads, 64, &w), bytes);
    const std::size_t k = n + 1, j = n;
    const std::size_t kp = k + std::size_t(gto::dubinsReductionPad(n));  // with the identity blocks
    struct Range {
      const void* p;
      std::size_t size;
    };
    std::vector<Range> ranges{{w.L, kp * sizeof(*w.L)},
                              {w.U, kp * sizeof(*w.U)},
                              {w.P, kp * sizeof(*w.P)},
                              {w.r, kp * sizeof(*w.r)},
                              {w.jac, j * sizeof(*w.jac)},
                              {w.w, k * sizeof(*w.w)},
                              {w.wt, k * sizeof(*w.wt)},
                              {w.dw, k * sizeof(*w.dw)},
                              {w.socW, k * sizeof(*w.socW)},
                              {w.gw, k * sizeof(*w.gw)},
                              {w.zl, k * sizeof(*w.zl)},
                              {w.zu, k * sizeof(*w.zu)},
                              {w.dzl, k * sizeof(*w.dzl)},
                              {w.dzu, k * sizeof(*w.dzu)},
                              {w.lam, j * sizeof(*w.lam)},
                              {w.dl, j * sizeof(*w.dl)},
                              {w.lamSoc, j * sizeof(*w.lamSoc)},
                              {w.c, j * sizeof(*w.c)},
                              {w.socC, j * sizeof(*w.socC)},
                              {w.partial, std::size_t(Work::kCompact ? gto::dubinsPartialScalars(threads)
                                                                     : threads * gto::kDubinsReduceWidth) *
                                              sizeof(T)},
                              {w.filter, 2 * 64 * sizeof(T)}};
    // The overlays may share bytes only with the arrays that are dead while they are used:
    // the elimination scratch (during factor()) with the step arrays; in the compact layout
    // the assembly's Hessian parts (from evaluate() to assemble()) with them too and the
    // Hessian tails (inside evaluate()) with P, in the plain one the tails with the step
    // arrays. The tails and the Hessian parts are used together, so they must not meet.
    const std::vector<const void*> deadArrays{w.wt, w.dw, w.socW, w.dzl, w.dzu, w.dl, w.lamSoc, w.socC};
    const std::vector<const void*> pOnly{w.P};
    const Range tail{w.tail, j * sizeof(*w.tail)};
    const Range hk{w.hk, k * sizeof(*w.hk)};
    std::vector<std::pair<Range, const std::vector<const void*>*>> scratch{
        {{w.elim, std::size_t(Work::elimCount(n)) * sizeof(*w.elim)}, &deadArrays},
        {tail, Work::kCompact ? &pOnly : &deadArrays}};
    if (Work::kCompact) {
      ranges.push_back({w.hb, k * sizeof(*w.hb)});
      scratch.push_back({hk, &deadArrays});
    } else {
      EXPECT_EQ(w.hb, nullptr);
      ranges.push_back(hk);
    }
    for (std::size_t a = 0; a < ranges.size(); ++a) {
      const auto* pa = static_cast<const unsigned char*>(ranges[a].p);
      EXPECT_EQ(reinterpret_cast<std::uintptr_t>(pa) % 16, 0u) << "array " << a;
      EXPECT_GE(pa, base);
      EXPECT_LE(pa + ranges[a].size, base + bytes) << "array " << a;
      for (std::size_t b = a + 1; b < ranges.size(); ++b) {
        const auto* pb = static_cast<const unsigned char*>(ranges[b].p);
        EXPECT_TRUE(pa + ranges[a].size <= pb || pb + ranges[b].size <= pa) << "arrays " << a << ", " << b;
      }
    }
    for (const auto& [sc, dead] : scratch) {
      const auto* pe = static_cast<const unsigned char*>(sc.p);
      EXPECT_EQ(reinterpret_cast<std::uintptr_t>(pe) % 16, 0u);
      EXPECT_GE(pe, base);
      EXPECT_LE(pe + sc.size, base + bytes);
      for (const Range& r : ranges) {
        const auto* pr = static_cast<const unsigned char*>(r.p);
        const bool overlaps = !(pe + sc.size <= pr || pr + r.size <= pe);
        const bool isDead = std::find(dead->begin(), dead->end(), r.p) != dead->end();
        if (!isDead) {
          EXPECT_FALSE(overlaps) << "an overlay meets a live array, n = " << n;
        }
      }
    }
    const auto* tailBegin = static_cast<const unsigned char*>(tail.p);
    const auto* hkBegin = static_cast<const unsigned char*>(hk.p);
    EXPECT_TRUE(tailBegin + tail.size <= hkBegin || hkBegin + hk.size <= tailBegin) << "n = " << n;
    if (Work::kCompact) {
      EXPECT_EQ(tail.p, static_cast<const void*>(w.P)) << "n = " << n;
      EXPECT_LE(tailBegin + tail.size, reinterpret_cast<const unsigned char*>(w.P + kp)) << "n = " << n;
    }
  }
}

TEST(DubinsBlockSolver, WorkspaceLayoutIsAlignedAndDisjoint) {
  checkWorkspaceLayout<float>();
  checkWorkspaceLayout<double>();
}

// What decides the kernel's occupancy: an H100 SM has 228 KB of shared memory and reserves
// 1 KB a block, and its registers are four files of 16K, one a scheduler, so at 169 to 255
// registers a thread two warps share a scheduler, 8 one-warp blocks an SM (with 216, float's
// shared-only kernel, too). At N = 32, 8 float blocks need at most 28,160 B each and 4 double
// blocks 57,344 B: float went from 36,736 B (6 blocks) to 30,944 (72822bc, 7) to 27,904 (compact
// factors, no stored border column or right-hand side: 8) to 24,240 (the compact layout);
// double from 61,536 (3) to 55,440 (4). The compact layout adds a block where shared memory is
// the bound, as at N = 37: 33,440 B, 6 blocks (38,032 B and 5 in the plain layout). A change
// that grows the workspace past these costs an edge per SM.
TEST(DubinsBlockSolver, WorkspaceKeepsItsBlocksPerSmAtN32AndN37) {
  const std::size_t smemPerSm = 228 * 1024, reserved = 1024;
  auto bytes = [](auto zero, int n) {
    using T = decltype(zero);
    return gto::DubinsBlockWork<T>::layout(nullptr, n, gto::dubinsBlockThreads(n), 64, nullptr);
  };
  const std::size_t f32 = bytes(0.0f, 32), d32 = bytes(0.0, 32), f37 = bytes(0.0f, 37);
  EXPECT_LE(8 * (f32 + reserved), smemPerSm) << f32 << " B";
  EXPECT_LE(4 * (d32 + reserved), smemPerSm) << d32 << " B";
  EXPECT_LE(6 * (f37 + reserved), smemPerSm) << f37 << " B";
}

// Aliasing the elimination scratch costs no bytes once n is moderate: the dead arrays
// (23 scalars a knot) cover (n + pad + 1) / 2 entries of 44 scalars. The reduction's identity
// blocks (dubinsReductionPad) add entries: at N = 8 or 37 (pad 8 and 11) the scratch reaches
// past the dead arrays, at N = 200 (pad 8) not. The assembly's Hessian parts (26 scalars a
// knot) reach 3 scalars a knot past them; the tails lie in P.
TEST(DubinsBlockSolver, EliminationScratchAddsNoWorkspaceFromN16) {
  for (int n : {16, 32, 64, 200, 1024}) {
    const int threads = gto::dubinsBlockThreads(n);
    gto::DubinsBlockWork<float> w;
    const std::size_t bytes = gto::DubinsBlockWork<float>::layout(nullptr, n, threads, 64, nullptr);
    std::vector<unsigned char> buf;
    unsigned char* base = alignedWorkspace(buf, bytes);
    gto::DubinsBlockWork<float>::layout(base, n, threads, 64, &w);
    const auto* socCEnd = reinterpret_cast<const unsigned char*>(w.socC + n);
    const auto* elimEnd = reinterpret_cast<const unsigned char*>(w.elim + gto::DubinsBlockWork<float>::elimCount(n));
    EXPECT_LE(elimEnd, socCEnd) << "n = " << n;
    const auto* hkEnd = reinterpret_cast<const unsigned char*>(w.hk + n + 1);
    EXPECT_LE(hkEnd, socCEnd + 3 * sizeof(float) * std::size_t(n + 1) + 16) << "n = " << n;
  }
}

// The Newton system at the warm start of real edges, solved by the cyclic reduction, against
// the assembled blocks: every residue of N mod 16 (the goal block's elimination level). Before
// the identity blocks of dubinsReductionPad, N = 2 mod 4 left residuals of 1e-5 to 1e-3 (the
// goal block singular to rounding, taken as regular), and odd N an exact zero pivot. Worst
// here: 1.1e-11 with the warm start's mu0 and multipliers, 4.8e-13 with a generic start's.
TEST(DubinsBlockSolver, CyclicReductionSolvesTheNewtonSystemAtEveryN) {
  const auto qs = gto::test::randomPairs(3, 808u, 1.0);
  const std::vector<gto::DubinsCar> cars{{1.0, 1.0}};
  for (int n = 2; n <= 40; ++n) {
    gto::SolveOptions opt;
    opt.intervals = n;
    opt.starts = 0;
    opt.dubinsWarmStart = true;
    const int threads = gto::dubinsBlockThreads(n);
    const gto::DubinsBlockOptions<double> bopt = gto::dubinsBlockOptions<double>(opt);
    const std::size_t bytes = gto::DubinsBlockWork<double>::layout(nullptr, n, threads, bopt.filterCap, nullptr);
    std::vector<unsigned char> buf;
    unsigned char* base = alignedWorkspace(buf, bytes);
    for (const EdgeQuery& q : qs) {
      gto::DubinsNlp<double> nlp;
      gto::DubinsPoint<double> x;
      gto::buildEdgeStart(q, cars[0], opt, 0, &nlp, &x);
      gto::DubinsBlockWork<double> wk;
      gto::DubinsBlockWork<double>::layout(base, n, threads, bopt.filterCap, &wk);
      // The warm start's own system (mu0 = 1e-4, multipliers on the central path, its
      // Sigma = z / s spread wider), then a generic start's (mu0 = 0.1, z = 1).
      for (const bool central : {true, false}) {
        ASSERT_TRUE(nlp.centralStart);
        for (int k = 0; k <= n; ++k) wk.w[k] = x.w[k];
        gto::DubinsBlockProblem<double> prob = gto::dubinsBlockProblem(nlp);
        if (!central) {
          prob.mu0 = 0.1;
          prob.centralStart = false;
        }
        const gto::CpuBlockExec ex(threads);
        using Solver = gto::DubinsBlockSolver<double, gto::CpuBlockExec>;
        Solver solver(ex, prob, bopt, wk);
        const double rel = gto::DubinsBlockSolverProbe<Solver>::kktResidual(solver, x.h, prob.mu0);
        EXPECT_GE(rel, 0.0) << "N = " << n << ": a diagonal block was singular";
        EXPECT_LE(rel, central ? 1e-10 : 1e-12) << "N = " << n << (central ? ", warm start's mu0" : ", mu0 = 0.1");
      }
    }
  }
}

// A second regularization attempt assembles the same Newton system as the first, bit for bit,
// though the factorization and the step between them overwrite the compact layout's Hessian
// parts (float): assembled again without evaluating them anew, the system differs there (so
// the check has teeth), and not in double's plain layout, which keeps them.
template <typename T>
void checkRetryAssembly() {
  const auto qs = gto::test::randomPairs(4, 909u, 1.0);
  const std::vector<gto::DubinsCar> cars{{1.0, 1.0}};
  for (int n : {9, 32, 37}) {
    gto::SolveOptions opt;
    opt.intervals = n;
    opt.starts = 0;
    opt.dubinsWarmStart = true;
    const int threads = gto::dubinsBlockThreads(n);
    const gto::DubinsBlockOptions<T> bopt = gto::dubinsBlockOptions<T>(opt);
    const std::size_t bytes = gto::DubinsBlockWork<T>::layout(nullptr, n, threads, bopt.filterCap, nullptr);
    std::vector<unsigned char> buf;
    unsigned char* base = alignedWorkspace(buf, bytes);
    for (const EdgeQuery& q : qs) {
      gto::DubinsNlp<T> nlp;
      gto::DubinsPoint<T> x;
      gto::buildEdgeStart(q, cars[0], opt, 0, &nlp, &x);
      gto::DubinsBlockWork<T> wk;
      gto::DubinsBlockWork<T>::layout(base, n, threads, bopt.filterCap, &wk);
      for (int k = 0; k <= n; ++k) wk.w[k] = x.w[k];
      const gto::DubinsBlockProblem<T> prob = gto::dubinsBlockProblem(nlp);
      const gto::CpuBlockExec ex(threads);
      using Solver = gto::DubinsBlockSolver<T, gto::CpuBlockExec>;
      Solver solver(ex, prob, bopt, wk);
      const auto a = gto::DubinsBlockSolverProbe<Solver>::retryAssemblies(solver, double(x.h), double(prob.mu0));
      EXPECT_TRUE(a.retry == a.first) << "N = " << n;
      EXPECT_EQ(a.stale == a.first, !gto::DubinsBlockWork<T>::kCompact) << "N = " << n;
    }
  }
}

TEST(DubinsBlockSolver, RegularizationRetryAssemblesTheSameSystem) {
  checkRetryAssembly<float>();
  checkRetryAssembly<double>();
}

// The warm start converges at every residue of N, in both precisions, and float lands on
// double's optimum. Before dubinsReductionPad, on the CPU here (census of 100 random edges):
// double failed 99 of 100 at N = 18 and every N = 2 mod 4 measured; float failed 89 at N = 9,
// 38 at 17, 85 at 31, 73 at 63 (odd N), 47 of 60 at N = 124. Double must converge on every
// edge; float on all but one per N (its tolerance floor: one edge here fails at N = 44).
TEST(DubinsBlockSolver, WarmStartConvergesAtEveryResidueOfN) {
  const auto qs = gto::test::randomPairs(8, 4242u, 2.0);
  for (int n : {6, 9, 10, 17, 18, 31, 44, 124}) {
    gto::SolveOptions opt;
    opt.intervals = n;
    opt.starts = 0;
    opt.dubinsWarmStart = true;
    const auto d = solveAll<double>(qs, opt, 0, false);
    opt.precision = gto::Precision::kFloat;
    const auto f = solveAll<float>(qs, opt, 0, false);
    int floatFailed = 0;
    for (std::size_t i = 0; i < qs.size(); ++i) {
      ASSERT_EQ(d[i].status, gto::EdgeStatus::kConverged)
          << "double, N = " << n << ", edge " << i << ": " << d[i].message;
      if (f[i].status != gto::EdgeStatus::kConverged) {
        ++floatFailed;
        continue;
      }
      EXPECT_LE(std::abs(f[i].cost - d[i].cost), 1e-3 * d[i].cost) << "N = " << n << ", edge " << i;
    }
    EXPECT_LE(floatFailed, 1) << "float, N = " << n;
  }
}

}  // namespace

// The Dubins warm start begins with a small barrier parameter and its multipliers on the
// central path (the generic starts keep mu0 = 0.1 and z = 1). From the same guess it must reach
// the same optimum as the default beginning, in fewer iterations over the batch (9.1 against
// 11.8 per edge on 400 census edges at N = 32 in double, on the CPU here).
TEST(DubinsBlockSolver, WarmStartBeginsOnTheCentralPathOfASmallBarrier) {
  const auto qs = gto::test::randomPairs(20, 31337u, 2.0);
  const gto::DubinsCar car{1.0, 1.0};
  gto::SolveOptions opt;
  opt.intervals = 32;
  opt.starts = 2;
  opt.dubinsWarmStart = true;
  gto::DubinsIpSolver<double> solver(opt);
  int itSmall = 0, itDefault = 0;
  for (const EdgeQuery& q : qs) {
    gto::DubinsNlp<double> nlp;
    gto::DubinsPoint<double> x;
    for (int s = 0; s < opt.starts; ++s) {
      gto::buildEdgeStart(q, car, opt, s, &nlp, &x);
      EXPECT_EQ(nlp.mu0, 0.1);
      EXPECT_FALSE(nlp.centralStart);
    }
    gto::buildEdgeStart(q, car, opt, opt.starts, &nlp, &x);  // the warm start
    EXPECT_EQ(nlp.mu0, gto::kDubinsWarmStartMu0);
    EXPECT_TRUE(nlp.centralStart);
    gto::DubinsPoint<double> x0 = x;
    const gto::DubinsSolveReport small = solver.solve(nlp, x);
    nlp.mu0 = 0.1;
    nlp.centralStart = false;
    const gto::DubinsSolveReport dflt = solver.solve(nlp, x0);
    ASSERT_EQ(small.status, gto::EdgeStatus::kConverged);
    ASSERT_EQ(dflt.status, gto::EdgeStatus::kConverged);
    EXPECT_NEAR(small.objective, dflt.objective, 1e-9 * std::abs(dflt.objective));
    itSmall += small.iterations;
    itDefault += dflt.iterations;
  }
  EXPECT_LT(itSmall, itDefault);
  std::printf("warm start, 20 edges at N = 32: %d iterations from mu0 = %g on the central path, %d from 0.1\n",
              itSmall, gto::kDubinsWarmStartMu0, itDefault);
}

// An initial barrier parameter outside (0, 1] is a caller's error: a clear exception, not a
// solve with mu = 0 (no barrier: the log terms' multipliers would be zero) or NaN.
TEST(DubinsBlockSolver, RejectsAnUnusableInitialBarrierParameter) {
  const auto qs = gto::test::randomPairs(1, 7u, 2.0);
  gto::SolveOptions opt;
  opt.intervals = 12;
  gto::DubinsIpSolver<double> solver(opt);
  for (const double mu0 : {0.0, -1e-3, 2.0, std::nan("")}) {
    gto::DubinsNlp<double> nlp;
    gto::DubinsPoint<double> x;
    gto::buildEdgeStart(qs[0], gto::DubinsCar{1.0, 1.0}, opt, 0, &nlp, &x);
    nlp.mu0 = mu0;
    EXPECT_THROW(solver.solve(nlp, x), std::invalid_argument) << "mu0 = " << mu0;
  }
}
