// Counted<T> (linalg/counted.h) and the batch FLOP census: every operation tallied by kind,
// the same roundings as T, and counted solves bit-identical to CpuSerial's.
#include "gto/linalg/counted.h"  // first: see its header comment

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <thread>
#include <vector>

#include "gto/colloc/backend.h"
#include "gto/linalg/core.h"
#include "test_pairs.h"

namespace {

using gto::Counted;
using gto::FlopCounts;

FlopCounts since(const FlopCounts& before) { return gto::flopTally() - before; }

template <typename T>
class CountedScalar : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(CountedScalar, Scalars);

TYPED_TEST(CountedScalar, EachOperationCountsOnceByKindAndRoundsAsT) {
  using T = TypeParam;
  using C = Counted<T>;
  std::mt19937 rng(5u);
  std::uniform_real_distribution<T> U(T(0.25), T(4));
  for (int trial = 0; trial < 50; ++trial) {
    const T a = U(rng), b = U(rng), c = U(rng);
    const C ca(a), cb(b), cc(c);
    const FlopCounts before = gto::flopTally();
    C r = ca + cb;
    EXPECT_EQ(r.value(), a + b);
    r = ca - cb * cc;  // one add, one mul
    EXPECT_EQ(r.value(), a - b * c);
    r = ca / cb;
    EXPECT_EQ(r.value(), a / b);
    r = gto::sqrt(ca);
    EXPECT_EQ(r.value(), gto::sqrt(a));
    r = gto::fmadd(ca, cb, cc);
    EXPECT_EQ(r.value(), gto::fmadd(a, b, c));
    r = gto::log(ca) + gto::exp(cb);  // two special, one add
    EXPECT_EQ(r.value(), gto::log(a) + gto::exp(b));
    C s, co;
    gto::sincos(ca, &s, &co);  // two special
    T sp, cp;
    gto::sincos(a, &sp, &cp);
    EXPECT_EQ(s.value(), sp);
    EXPECT_EQ(co.value(), cp);
    r = -ca;  // sign flips, comparisons and min/max are no FLOPs
    r = gto::abs(r);
    r = gto::max(ca, cb);
    const bool lt = ca < cb;
    EXPECT_EQ(lt, a < b);
    r = ca;
    r *= cb;
    r += cc;
    r -= ca;
    r /= cc;
    EXPECT_EQ(r.value(), (((a * b) + c) - a) / c);
    const FlopCounts d = since(before);
    EXPECT_EQ(d.add, 5u);
    EXPECT_EQ(d.mul, 2u);
    EXPECT_EQ(d.fma, 1u);
    EXPECT_EQ(d.div, 2u);
    EXPECT_EQ(d.sqrt, 1u);
    EXPECT_EQ(d.special, 4u);
    EXPECT_EQ(d.flops(), 5u + 2u + 2u + 2u + 1u);
  }
}

TYPED_TEST(CountedScalar, MatrixProductMatchesThePlainOneBitForBitAndCountsNCubedMultiplies) {
  using T = TypeParam;
  using C = Counted<T>;
  std::mt19937 rng(9u);
  std::uniform_real_distribution<T> U(T(-1), T(1));
  gto::Matrix<T, 5, 5> a, b;
  gto::Matrix<C, 5, 5> ca, cb;
  for (int i = 0; i < 25; ++i) {
    a[i] = U(rng);
    b[i] = U(rng);
    ca[i] = C(a[i]);
    cb[i] = C(b[i]);
  }
  const FlopCounts before = gto::flopTally();
  const gto::Matrix<C, 5, 5> cp = ca * cb;
  const FlopCounts d = since(before);
  const gto::Matrix<T, 5, 5> p = a * b;
  for (int i = 0; i < 25; ++i) EXPECT_EQ(cp[i].value(), p[i]) << i;
  // 25 dot products of length 5: 125 products, each a mul or the product half of an fma, and
  // 100 sums (an fma's add half, or an add): 2 n^3 - n^2 FLOPs however the product is written.
  EXPECT_EQ(d.mul + d.fma, 125u);
  EXPECT_EQ(d.add + d.fma, 100u);
  EXPECT_EQ(d.flops(), 225u);
}

/// The census of a batch: results equal to CpuSerial's, counts the same on a second run.
void expectCensusMatchesSerial(gto::Precision precision, int n, int count, unsigned seed) {
  const auto qs = gto::test::randomPairs(count, seed, 2.0);
  const std::vector<gto::DubinsCar> cars{{1.5, 2.0}};
  gto::SolveOptions opt;
  opt.precision = precision;
  opt.intervals = n;
  opt.starts = 0;
  opt.dubinsWarmStart = true;
  const auto ref = gto::CpuSerialBackend().solve(qs, cars, opt);
  const gto::FlopCensus a = gto::countDubinsFlops(qs, cars, opt);
  const gto::FlopCensus b = gto::countDubinsFlops(qs, cars, opt);
  ASSERT_EQ(a.results.size(), ref.size());
  long long iterations = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const gto::EdgeResult& r = a.results[i];
    EXPECT_EQ(r.status, ref[i].status) << i;
    EXPECT_EQ(std::memcmp(&r.cost, &ref[i].cost, sizeof(double)), 0) << i;
    EXPECT_EQ(std::memcmp(&r.maxDefect, &ref[i].maxDefect, sizeof(double)), 0) << i;
    EXPECT_EQ(r.totalIterations, ref[i].totalIterations) << i;
    ASSERT_EQ(r.trajectory.states.size(), ref[i].trajectory.states.size()) << i;
    EXPECT_EQ(std::memcmp(r.trajectory.states.data(), ref[i].trajectory.states.data(),
                          r.trajectory.states.size() * sizeof(r.trajectory.states[0])),
              0)
        << i;
    iterations += ref[i].totalIterations;
  }
  EXPECT_EQ(a.iterations, iterations);
  EXPECT_GT(a.iterations, 0);
  EXPECT_EQ(a.counts.flops(), b.counts.flops());
  EXPECT_EQ(a.counts.special, b.counts.special);
  EXPECT_GT(a.counts.add, 0u);
  EXPECT_GT(a.counts.mul, 0u);
  EXPECT_GT(a.counts.fma, 0u);
  EXPECT_GT(a.counts.div, 0u);
  EXPECT_GT(a.counts.sqrt, 0u);
  EXPECT_GT(a.counts.special, 0u);
}

TEST(FlopCensus, FloatSolvesAreCpuSerialsBitForBit) {
  expectCensusMatchesSerial(gto::Precision::kFloat, 32, 24, 31u);
  expectCensusMatchesSerial(gto::Precision::kFloat, 47, 12, 32u);  // odd N, padded reduction
}

TEST(FlopCensus, DoubleSolvesAreCpuSerialsBitForBit) {
  expectCensusMatchesSerial(gto::Precision::kDouble, 32, 24, 33u);
  expectCensusMatchesSerial(gto::Precision::kDouble, 300, 4, 34u);  // N above the thread count
}

TEST(FlopCensus, BatchCountIsTheSumOfItsEdgesCounts) {
  // The batch is split among the cores, and a worker's edges (and an edge's starts) add to one
  // tally: counted one edge at a time, the same edges must give the same sums. More edges than
  // cores, and several starts an edge, so that every tally takes several solves.
  const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
  const auto qs = gto::test::randomPairs(int(2 * cores + 3), 51u, 2.0);
  const std::vector<gto::DubinsCar> cars{{1.2, 1.8}};
  gto::SolveOptions opt;
  opt.precision = gto::Precision::kFloat;
  opt.intervals = 19;
  opt.starts = 2;
  opt.dubinsWarmStart = true;
  const gto::FlopCensus batch = gto::countDubinsFlops(qs, cars, opt);
  FlopCounts sum;
  long long iterations = 0;
  for (const gto::EdgeQuery& q : qs) {
    const gto::FlopCensus one = gto::countDubinsFlops({&q, 1}, cars, opt);
    sum += one.counts;
    iterations += one.iterations;
  }
  EXPECT_EQ(batch.iterations, iterations);
  EXPECT_EQ(batch.counts.add, sum.add);
  EXPECT_EQ(batch.counts.mul, sum.mul);
  EXPECT_EQ(batch.counts.fma, sum.fma);
  EXPECT_EQ(batch.counts.div, sum.div);
  EXPECT_EQ(batch.counts.sqrt, sum.sqrt);
  EXPECT_EQ(batch.counts.special, sum.special);
  long long kept = 0;  // the iterations of each edge's kept start: fewer if others were solved
  for (const gto::EdgeResult& r : batch.results) kept += r.iterations;
  EXPECT_GT(batch.iterations, kept);
}

TEST(FlopCensus, WorkPerIterationGrowsLinearlyInN) {
  // Every phase of a Newton iteration is O(N) (cyclic reduction included): per iteration the
  // count at 4N is about four times that at N (the O(1) scalar work and the O(log N) folds
  // keep it a little under).
  const auto qs = gto::test::randomPairs(8, 41u, 1.0);
  const std::vector<gto::DubinsCar> cars{{1.0, 1.0}};
  gto::SolveOptions opt;
  opt.precision = gto::Precision::kDouble;
  opt.starts = 0;
  opt.dubinsWarmStart = true;
  double perIteration[2];
  const int ns[2] = {64, 256};
  for (int i = 0; i < 2; ++i) {
    opt.intervals = ns[i];
    const gto::FlopCensus c = gto::countDubinsFlops(qs, cars, opt);
    ASSERT_GT(c.iterations, 0);
    perIteration[i] = double(c.counts.flops()) / double(c.iterations);
  }
  const double ratio = perIteration[1] / perIteration[0];
  EXPECT_GT(ratio, 3.5) << perIteration[0] << " " << perIteration[1];
  EXPECT_LT(ratio, 4.2) << perIteration[0] << " " << perIteration[1];
}

TEST(FlopCensus, BatchErrorsThrowAsTheBackendsDo) {
  const auto qs = gto::test::randomPairs(2, 1u, 1.0);
  gto::SolveOptions opt;
  EXPECT_THROW(gto::countDubinsFlops(qs, {}, opt), std::invalid_argument);
  opt.intervals = 1;
  const std::vector<gto::DubinsCar> cars{{1.0, 1.0}};
  EXPECT_THROW(gto::countDubinsFlops(qs, cars, opt), std::invalid_argument);
}

}  // namespace
