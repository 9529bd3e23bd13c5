// The phased solver's phases on the CPU block runner: the kernel's algorithm checked on
// every commit without a GPU. Items of one phase must not depend on each other (else the
// GPU races): running the threads of every phase in reverse order must change nothing, bit
// for bit. The thread count only reorders the reductions: same statuses, same optimum.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "colloc/test_pairs.h"
#include "gto/colloc/dubins_edge.h"

namespace {

using gto::EdgeQuery;
using gto::EdgeResult;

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

// The workspace layout: every array 16-byte aligned, disjoint, inside the reported size.
TEST(DubinsBlockSolver, WorkspaceLayoutIsAlignedAndDisjoint) {
  for (int n : {2, 31, 32, 1024, 4096}) {
    const int threads = gto::dubinsBlockThreads(n);
    EXPECT_GE(threads, 32);
    EXPECT_LE(threads, 256);
    EXPECT_EQ(threads % 32, 0);
    const std::size_t bytes = gto::DubinsBlockWork<double>::layout(nullptr, n, threads, 64, nullptr);
    std::vector<unsigned char> buf(bytes + 16);
    unsigned char* base = buf.data() + (16 - reinterpret_cast<std::uintptr_t>(buf.data()) % 16) % 16;
    gto::DubinsBlockWork<double> w;
    EXPECT_EQ(gto::DubinsBlockWork<double>::layout(base, n, threads, 64, &w), bytes);
    const std::size_t k = n + 1, j = n;
    struct Range {
      const void* p;
      std::size_t size;
    };
    const std::vector<Range> ranges{{w.L, k * sizeof(*w.L)},
                                    {w.U, k * sizeof(*w.U)},      {w.P, k * sizeof(*w.P)},
                                    {w.r, k * sizeof(*w.r)},      {w.jac, j * sizeof(*w.jac)},
                                    {w.hk, k * sizeof(*w.hk)},    {w.w, k * sizeof(*w.w)},
                                    {w.wt, k * sizeof(*w.wt)},    {w.dw, k * sizeof(*w.dw)},
                                    {w.socW, k * sizeof(*w.socW)}, {w.gw, k * sizeof(*w.gw)},
                                    {w.zl, k * sizeof(*w.zl)},    {w.zu, k * sizeof(*w.zu)},
                                    {w.dzl, k * sizeof(*w.dzl)},  {w.dzu, k * sizeof(*w.dzu)},
                                    {w.lam, j * sizeof(*w.lam)},  {w.dl, j * sizeof(*w.dl)},
                                    {w.lamSoc, j * sizeof(*w.lamSoc)}, {w.c, j * sizeof(*w.c)},
                                    {w.socC, j * sizeof(*w.socC)},
                                    {w.partial, threads * gto::kDubinsReduceWidth * sizeof(double)},
                                    {w.filter, 2 * 64 * sizeof(double)}};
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
    // The elimination scratch and the Hessian tails may overlap only the arrays that are
    // dead while they are used (during factor(), during evaluate()).
    const std::vector<const void*> dead{w.wt, w.dw, w.socW, w.dzl, w.dzu, w.dl, w.lamSoc, w.socC};
    const std::vector<Range> scratch{
        {w.elim, std::size_t(gto::DubinsBlockWork<double>::elimCount(n)) * sizeof(*w.elim)},
        {w.tail, j * sizeof(*w.tail)}};
    for (const Range& sc : scratch) {
      const auto* pe = static_cast<const unsigned char*>(sc.p);
      EXPECT_EQ(reinterpret_cast<std::uintptr_t>(pe) % 16, 0u);
      EXPECT_GE(pe, base);
      EXPECT_LE(pe + sc.size, base + bytes);
      for (const Range& r : ranges) {
        const auto* pr = static_cast<const unsigned char*>(r.p);
        const bool overlaps = !(pe + sc.size <= pr || pr + r.size <= pe);
        const bool isDead = std::find(dead.begin(), dead.end(), r.p) != dead.end();
        if (!isDead) {
          EXPECT_FALSE(overlaps) << "scratch overlaps a live array, n = " << n;
        }
      }
    }
  }
}

// What decides the kernel's occupancy at N = 32: an H100 SM has 228 KB of shared memory and
// reserves 1 KB a block, so 8 float blocks need at most 28,160 B each and 4 double blocks
// 57,344 B (registers allow 8 one-warp blocks at up to 255 a thread). Float went from 36,736 B
// (6 blocks) to 30,944 (72822bc, 7) to 27,904 (compact factors, no stored border column or
// right-hand side: 8); double from 61,536 (3) to 55,440 (4). A change that grows the
// workspace past these costs an edge per SM.
TEST(DubinsBlockSolver, WorkspaceAtN32LetsEightFloatOrFourDoubleBlocksShareAnSm) {
  const int n = 32, threads = gto::dubinsBlockThreads(n);
  const std::size_t smemPerSm = 228 * 1024, reserved = 1024;
  const std::size_t f = gto::DubinsBlockWork<float>::layout(nullptr, n, threads, 64, nullptr);
  const std::size_t d = gto::DubinsBlockWork<double>::layout(nullptr, n, threads, 64, nullptr);
  EXPECT_LE(8 * (f + reserved), smemPerSm) << f << " B";
  EXPECT_LE(4 * (d + reserved), smemPerSm) << d << " B";
}

// Aliasing the elimination scratch costs no bytes once n is moderate: the dead arrays
// (23 scalars a knot) cover (n + 1) / 2 entries of 44 scalars, and the n Hessian tails of
// 14 scalars.
TEST(DubinsBlockSolver, EliminationScratchAddsNoWorkspaceFromN8) {
  for (int n : {8, 16, 32, 37, 200, 1024}) {
    const int threads = gto::dubinsBlockThreads(n);
    gto::DubinsBlockWork<float> w;
    const std::size_t bytes = gto::DubinsBlockWork<float>::layout(nullptr, n, threads, 64, nullptr);
    std::vector<unsigned char> buf(bytes + 16);
    unsigned char* base = buf.data() + (16 - reinterpret_cast<std::uintptr_t>(buf.data()) % 16) % 16;
    gto::DubinsBlockWork<float>::layout(base, n, threads, 64, &w);
    const auto* socCEnd = reinterpret_cast<const unsigned char*>(w.socC + n);
    const auto* elimEnd = reinterpret_cast<const unsigned char*>(w.elim + gto::DubinsBlockWork<float>::elimCount(n));
    EXPECT_LE(elimEnd, socCEnd) << "n = " << n;
    const auto* tailEnd = reinterpret_cast<const unsigned char*>(w.tail + n);
    EXPECT_LE(tailEnd, socCEnd) << "n = " << n;
  }
}

}  // namespace
