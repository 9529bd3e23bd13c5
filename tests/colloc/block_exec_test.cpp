// The block runners' reductions: CpuBlockExec folds its partials by the pairwise tree that
// block_exec.h documents (checked against an independent pairing of a list), and the CUDA
// runner, which does the tree with warp shuffles, gives the same bits on every thread.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "colloc/block_exec_device.h"
#include "gto/colloc/block_exec.h"
#if defined(GTO_HAVE_CUDA_BACKEND)
#include "cuda/cuda_backend.h"
#endif

namespace {

using V2 = gto::Vector<double, 2>;

std::vector<double> randomItems(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> d(1, 7);
  std::vector<double> v(static_cast<std::size_t>(count));
  for (double& x : v) x = d(rng);
  return v;
}

V2 item(const std::vector<double>& items, int k) {
  V2 v;
  v[0] = items[static_cast<std::size_t>(k)];
  v[1] = double(k);
  return v;
}

// The reference: thread t folds items t, t + T, ... from zero; then neighbours pair up,
// level by level, an odd last one waiting for the next level.
V2 pairwiseReference(const std::vector<double>& items, int threads) {
  const int count = int(items.size());
  const gto::test::OrderFold comb;
  std::vector<V2> level;
  for (int t = 0; t < threads && t < count; ++t) {
    V2 acc = V2::zero();
    for (int k = t; k < count; k += threads) comb(acc, item(items, k));
    level.push_back(acc);
  }
  while (level.size() > 1) {
    std::vector<V2> next;
    for (std::size_t i = 0; i < level.size(); i += 2) {
      V2 a = level[i];
      if (i + 1 < level.size()) comb(a, level[i + 1]);
      next.push_back(a);
    }
    level = next;
  }
  return level[0];
}

V2 cpuReduce(const std::vector<double>& items, int threads, bool reversed) {
  const gto::CpuBlockExec ex(threads, reversed);
  std::vector<double> partial(2 * static_cast<std::size_t>(threads));
  return ex.reduce(int(items.size()), V2::zero(), partial.data(), [&](int k) { return item(items, k); },
                   gto::test::OrderFold{});
}

const int kThreads[] = {32, 64, 96, 128, 256};
const int kCounts[] = {1, 2, 3, 5, 17, 31, 32, 33, 63, 64, 65, 100, 129, 255, 256, 257, 700};

TEST(CpuBlockExec, ReduceFoldsPartialsByAPairwiseTree) {
  for (int threads : kThreads) {
    for (int count : kCounts) {
      const std::vector<double> items = randomItems(count, 1000u + unsigned(count));
      const V2 ref = pairwiseReference(items, threads);
      for (bool reversed : {false, true}) {
        const V2 got = cpuReduce(items, threads, reversed);
        EXPECT_EQ(got[0], ref[0]) << threads << " threads, " << count << " items";
        EXPECT_EQ(got[1], double(count - 1));
      }
    }
  }
  // The fold is order-sensitive, so the check above has teeth: with four partials (3 x each
  // item, folded from zero) a chain in thread order gives another value than the tree.
  const std::vector<double> items = randomItems(4, 7u);
  const gto::test::OrderFold comb;
  std::vector<V2> p(4);
  for (int t = 0; t < 4; ++t) {
    p[std::size_t(t)] = V2::zero();
    comb(p[std::size_t(t)], item(items, t));
  }
  V2 chain = p[0];
  for (int t = 1; t < 4; ++t) comb(chain, p[std::size_t(t)]);
  V2 left = p[0], right = p[2];
  comb(left, p[1]);
  comb(right, p[3]);
  comb(left, right);
  const V2 got = cpuReduce(items, 32, false);
  EXPECT_EQ(got[0], left[0]);
  EXPECT_NE(got[0], chain[0]);
}

#if defined(GTO_HAVE_CUDA_BACKEND)
TEST(CudaBlockExec, ReduceFoldsLikeTheCpuRunnerBitForBit) {
  if (gto::CudaBackend::deviceCount() == 0) GTEST_SKIP() << "no CUDA device";
  for (int threads : kThreads) {
    for (int count : kCounts) {
      const std::vector<double> items = randomItems(count, 1000u + unsigned(count));
      const V2 ref = cpuReduce(items, threads, false);
      std::string err;
      const std::vector<double> out = gto::test::deviceReduce(items, threads, &err);
      ASSERT_FALSE(out.empty()) << err;
      for (int t = 0; t < threads; ++t) {
        EXPECT_EQ(out[2 * std::size_t(t)], ref[0]) << threads << " threads, " << count << " items, thread " << t;
        EXPECT_EQ(out[2 * std::size_t(t) + 1], ref[1]) << threads << " threads, " << count << " items, thread " << t;
      }
    }
  }
}
#endif

}  // namespace
