// parallelFor on the process's pool: every index once, exceptions, nested and concurrent
// callers (the pool is busy: threads of their own), many calls in a row.
#include "gto/parallel_for.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace gto {
namespace {

// Every index of [begin, end) exactly once, for random ranges and grain sizes.
TEST(ParallelFor, VisitsEveryIndexOnce) {
  std::mt19937 rng(41);
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t begin = rng() % 50, count = rng() % 3000, grain = 1 + rng() % 70;
    std::vector<std::atomic<int>> hits(begin + count);
    parallelFor(begin, begin + count, grain, [&](std::size_t i) { hits[i].fetch_add(1); });
    for (std::size_t i = 0; i < begin + count; ++i) ASSERT_EQ(hits[i].load(), i < begin ? 0 : 1) << trial << " " << i;
  }
}

// The pool's threads take part: with enough work and cores, more than the caller works.
TEST(ParallelFor, RunsOnSeveralThreads) {
  if (std::thread::hardware_concurrency() < 2) GTEST_SKIP() << "one hardware thread here";
  EXPECT_EQ(detail::ForkJoinPool::instance().threads(), std::thread::hardware_concurrency() - 1);
  std::mutex m;
  std::vector<std::thread::id> ids;
  parallelFor(0, 64, 1, [&](std::size_t) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    std::lock_guard<std::mutex> lock(m);
    if (std::find(ids.begin(), ids.end(), std::this_thread::get_id()) == ids.end())
      ids.push_back(std::this_thread::get_id());
  });
  EXPECT_GE(ids.size(), 2u);
}

// The first exception by range comes back once every index has run.
TEST(ParallelFor, RethrowsTheFirstException) {
  std::atomic<int> ran{0};
  try {
    parallelFor(0, 1000, 10, [&](std::size_t i) {
      ran.fetch_add(1);
      if (i == 990 || i == 20) throw std::runtime_error("at " + std::to_string(i));
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "at 20");
  }
  // Each range stops at its throw; the others run to their end.
  EXPECT_GT(ran.load(), 500);
  // The pool still works after a job that threw.
  std::atomic<int> sum{0};
  parallelFor(0, 500, 1, [&](std::size_t i) { sum.fetch_add(int(i)); });
  EXPECT_EQ(sum.load(), 499 * 500 / 2);
}

// parallelFor inside parallelFor, and from several threads at once: no deadlock, every index.
TEST(ParallelFor, NestedAndConcurrentCallers) {
  std::atomic<long> total{0};
  parallelFor(0, 40, 1, [&](std::size_t) { parallelFor(0, 100, 1, [&](std::size_t j) { total.fetch_add(long(j)); }); });
  EXPECT_EQ(total.load(), 40L * 4950);

  std::vector<std::thread> callers;
  std::vector<long> sums(6, 0);
  for (int c = 0; c < 6; ++c)
    callers.emplace_back([&, c] {
      for (int rep = 0; rep < 50; ++rep) {
        std::atomic<long> s{0};
        parallelFor(0, 300, 4, [&](std::size_t i) { s.fetch_add(long(i) + c); });
        sums[c] += s.load();
      }
    });
  for (std::thread& t : callers) t.join();
  for (int c = 0; c < 6; ++c) EXPECT_EQ(sums[c], 50L * (299L * 300 / 2 + 300L * c)) << c;
}

// The spin time before the pool's threads sleep: GTO_POOL_SPIN_US, 1 ms by default (read here
// call by call; the process's pool read it once, at its start). And that pool runs every job
// both back to back, while its threads spin, and 3 ms apart, after they have gone to sleep.
TEST(ParallelFor, SpinTimeFromTheEnvironment) {
  const char* old = std::getenv("GTO_POOL_SPIN_US");
  const std::string saved = old != nullptr ? old : "";
  ::unsetenv("GTO_POOL_SPIN_US");
  EXPECT_EQ(detail::poolSpinTime().count(), 1000);
  ::setenv("GTO_POOL_SPIN_US", "250", 1);
  EXPECT_EQ(detail::poolSpinTime().count(), 250);
  ::setenv("GTO_POOL_SPIN_US", "0", 1);
  EXPECT_EQ(detail::poolSpinTime().count(), 0);
  ::setenv("GTO_POOL_SPIN_US", "fast", 1);
  EXPECT_EQ(detail::poolSpinTime().count(), 0);
  ::setenv("GTO_POOL_SPIN_US", "-5", 1);
  EXPECT_EQ(detail::poolSpinTime().count(), 0);
  if (old != nullptr)
    ::setenv("GTO_POOL_SPIN_US", saved.c_str(), 1);
  else
    ::unsetenv("GTO_POOL_SPIN_US");
  for (int rep = 0; rep < 40; ++rep) {
    std::atomic<long> s{0};
    parallelFor(0, 1000, 8, [&](std::size_t i) { s.fetch_add(long(i)); });
    EXPECT_EQ(s.load(), 999L * 1000 / 2);
    if (rep % 8 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(3));  // past the spin
  }
}

// spinUntil: true as soon as the condition holds, false after its time when it never does.
TEST(ParallelFor, SpinUntilStopsOnTheConditionOrTheTime) {
  std::atomic<bool> flag{false};
  std::thread setter([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    flag = true;
  });
  EXPECT_TRUE(detail::spinUntil([&] { return flag.load(); }, std::chrono::microseconds(5000000)));
  setter.join();
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(detail::spinUntil([] { return false; }, std::chrono::microseconds(3000)));
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::microseconds(3000));
  EXPECT_FALSE(detail::spinUntil([] { return false; }, std::chrono::microseconds(0)));
}

}  // namespace
}  // namespace gto
