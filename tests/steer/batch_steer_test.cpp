// BatchSteer: results equal the backend's own, certificates (dense, not at the knots), the
// cache and its counters, bad input, the "auto" fallback, threads, PathGeometric conversion.
#include "gto/steer/batch_steer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

#include <ompl/base/SpaceInformation.h>

#include "steer/steer_test_util.h"
#ifdef GTO_HAVE_CUDA_BACKEND
#include "cuda/cuda_backend.h"
#endif
#include "gto/env/clearance.h"

namespace {

using gto::EdgeResult;
using gto::EdgeStatus;
using gto::steer::BatchSteer;
using gto::steer::PosePair;
using gto::steer::SteerEdge;

std::vector<PosePair> randomPairs(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<PosePair> pairs(n);
  for (auto& p : pairs) {
    const double r = 2 + 10 * u(rng), a = 2 * M_PI * u(rng);
    p.start = {5 + 20 * u(rng), 5 + 20 * u(rng), 2 * M_PI * u(rng) - M_PI};
    p.goal = {p.start[0] + r * std::cos(a), p.start[1] + r * std::sin(a), 2 * M_PI * u(rng) - M_PI};
  }
  return pairs;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// Field-by-field bitwise equality of two results (knots included).
void expectSameResult(const EdgeResult& a, const EdgeResult& b, std::size_t i) {
  EXPECT_EQ(a.status, b.status) << i;
  EXPECT_TRUE(sameBits(a.cost, b.cost)) << i << ": " << a.cost << " vs " << b.cost;
  EXPECT_TRUE(sameBits(a.tf, b.tf)) << i;
  EXPECT_TRUE(sameBits(a.maxDefect, b.maxDefect)) << i;
  EXPECT_TRUE(sameBits(a.maxBoundViolation, b.maxBoundViolation)) << i;
  EXPECT_EQ(a.iterations, b.iterations) << i;
  EXPECT_EQ(a.start, b.start) << i;
  ASSERT_EQ(a.trajectory.states.size(), b.trajectory.states.size()) << i;
  for (std::size_t k = 0; k < a.trajectory.states.size(); ++k) {
    for (int j = 0; j < 3; ++j) EXPECT_TRUE(sameBits(a.trajectory.states[k][j], b.trajectory.states[k][j])) << i;
    EXPECT_TRUE(sameBits(a.trajectory.controls[k], b.trajectory.controls[k])) << i;
    EXPECT_TRUE(sameBits(a.trajectory.times[k], b.trajectory.times[k])) << i;
  }
}

std::vector<EdgeResult> backendResults(const std::vector<PosePair>& pairs, const gto::steer::BatchSteerConfig& c) {
  std::vector<gto::EdgeQuery> qs(pairs.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    qs[i].start = pairs[i].start;
    qs[i].goal = pairs[i].goal;
  }
  gto::CpuSerialBackend backend;
  return backend.solve(qs, std::vector<gto::DubinsCar>{c.car}, c.solve);
}

TEST(BatchSteer, ResultsEqualTheBackendsOwn) {
  const auto cfg = gto::test::testConfig();
  BatchSteer steer(cfg);
  EXPECT_STREQ(steer.backendName(), "serial");
  const auto pairs = randomPairs(40, gto::test::kSteerSeed);
  const auto got = steer.steer(pairs);
  const auto ref = backendResults(pairs, cfg);
  ASSERT_EQ(got.size(), pairs.size());
  int certified = 0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    expectSameResult(got[i].result, ref[i], i);
    // No forest: certified exactly when converged within the tolerances.
    const bool within = ref[i].maxDefect <= steer.defectTol() && ref[i].maxBoundViolation <= steer.boundTol();
    EXPECT_EQ(got[i].cert.certified, ref[i].status == EdgeStatus::kConverged && within) << i;
    EXPECT_EQ(got[i].cert.collisionFree, ref[i].status == EdgeStatus::kConverged) << i;
    certified += got[i].cert.certified ? 1 : 0;
  }
  EXPECT_GE(certified, 38);  // these pairs are easy; most must certify or the test means little
  EXPECT_EQ(steer.stats().solved, pairs.size());
  EXPECT_EQ(steer.stats().calls, 1u);
  // The documented defaults: 10 * max(1, rho) * primalTol and 10 * (v / rho) * primalTol.
  EXPECT_DOUBLE_EQ(steer.defectTol(), 10 * 2.0 * cfg.solve.primalTol);
  EXPECT_DOUBLE_EQ(steer.boundTol(), 10 * 0.5 * cfg.solve.primalTol);
}

TEST(BatchSteer, EdgeThroughATreeIsNotCertifiedEvenWithEveryKnotOutsideIt) {
  // A straight edge (0, 0) -> (20, 0): 16 knots 1.25 m apart. A tree of radius 0.3 m halfway
  // between knots 4 and 5 lies on the spline, 0.625 m from both knots.
  const gto::env::Forest2D forest({-5, -5, 25, 5}, {{5.625, 0.0, 0.3}});
  auto cfg = gto::test::testConfig(2.0, &forest);
  BatchSteer steer(cfg);
  const SteerEdge e = steer.steerOne({0, 0, 0}, {20, 0, 0});
  ASSERT_EQ(e.result.status, EdgeStatus::kConverged);
  EXPECT_NEAR(e.result.cost, 20.0, 1e-9);
  for (const auto& k : e.trajectory().states) EXPECT_GT(forest.clearance(k[0], k[1]), 0.3) << "knot in the tree";
  EXPECT_TRUE(e.cert.converged);
  EXPECT_TRUE(e.cert.boundsMet);
  EXPECT_FALSE(e.cert.collisionFree);
  EXPECT_FALSE(e.cert.certified);
  EXPECT_LT(e.cert.minClearance, 0.0);
  // The same edge beside the tree is certified, with the clearance the geometry gives.
  const SteerEdge beside = steer.steerOne({0, 1, 0}, {20, 1, 0});
  EXPECT_TRUE(beside.cert.certified);
  EXPECT_NEAR(beside.cert.minClearance, 0.7, 0.011);  // certified bound, within the 1 cm slack
  EXPECT_LE(beside.cert.minClearance, 0.7 + 1e-9);
  // A margin larger than the clearance rejects it.
  cfg.margin = 0.8;
  BatchSteer strict(cfg);
  EXPECT_FALSE(strict.steerOne({0, 1, 0}, {20, 1, 0}).cert.certified);
}

/// Every certificate's clearance is the host check of its own trajectory, bit for bit,
/// whichever checker computed it; returns how many edges were checked.
int expectHostClearance(const std::vector<SteerEdge>& got, const gto::env::Forest2D& forest, double margin) {
  int checked = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (!got[i].cert.converged) continue;
    const auto rep = gto::env::trajectoryClearance(forest, got[i].trajectory(), margin);
    EXPECT_TRUE(sameBits(got[i].cert.minClearance, rep.minClearance)) << i;
    EXPECT_EQ(got[i].cert.collisionFree, rep.collisionFree) << i;
    ++checked;
  }
  return checked;
}

TEST(BatchSteer, ClearanceRunsOnTheSolvingBackendsChecker) {
  gto::env::ForestParams fp;
  fp.bounds = {0, 0, 30, 30};
  fp.trees = 25;
  fp.minRadius = 0.5;
  fp.maxRadius = 1.5;
  fp.clearStart = {4, 4};
  fp.clearGoal = {26, 26};
  fp.clearRadius = 2;
  fp.seed = 3;
  const gto::env::Forest2D forest = gto::env::generateForest(fp);
  const auto pairs = randomPairs(60, 17);
  for (const char* backend : {"serial", "parallel"}) {
    auto cfg = gto::test::testConfig(2.0, &forest);
    cfg.backend = backend;
    cfg.threads = 2;
    cfg.margin = 0.1;
    BatchSteer steer(cfg);
    EXPECT_STREQ(steer.clearanceName(), backend);
    const auto got = steer.steer(pairs);
    int free = 0;
    for (const auto& e : got) free += e.cert.collisionFree ? 1 : 0;
    EXPECT_GE(expectHostClearance(got, forest, 0.1), 50) << backend;
    EXPECT_GT(free, 5) << backend;
    EXPECT_LT(free, 55) << backend;  // both outcomes, or the comparison means little
    EXPECT_GT(steer.stats().checkSeconds, 0.0);
    EXPECT_EQ(steer.stats().checkDeviceSeconds, 0.0);  // host checks: no device share
  }
  BatchSteer none(gto::test::testConfig());
  EXPECT_STREQ(none.clearanceName(), "none");
}

#ifdef GTO_HAVE_CUDA_BACKEND
TEST(BatchSteer, CudaBackendChecksClearanceOnTheGpu) {
  if (gto::CudaBackend::deviceCount() == 0) GTEST_SKIP() << "no CUDA device";
  const gto::env::Forest2D forest = gto::test::smallForest();
  auto cfg = gto::test::testConfig(2.0, &forest);
  cfg.backend = "cuda";
  BatchSteer steer(cfg);
  EXPECT_STREQ(steer.clearanceName(), "cuda");
  const auto pairs = randomPairs(200, 23);
  const auto got = steer.steer(pairs);
  EXPECT_GE(expectHostClearance(got, forest, 0.0), 180);
  // The device's share of the checks is counted, within their wall time, and reset.
  const gto::steer::SteerStats st = steer.stats();
  EXPECT_GT(st.checkDeviceSeconds, 0.0);
  EXPECT_LE(st.checkDeviceSeconds, st.checkSeconds);
  steer.resetStats();
  EXPECT_EQ(steer.stats().checkDeviceSeconds, 0.0);
  // One edge alone (certify() of a single result) goes through the same checker.
  EXPECT_TRUE(sameBits(steer.certify(got[7].result).minClearance, got[7].cert.minClearance));
}
#endif

TEST(BatchSteer, CacheHitsAreIdenticalAndNotSolvedAgain) {
  BatchSteer steer(gto::test::testConfig());
  const auto pairs = randomPairs(12, gto::test::kSteerSeed + 2);
  const auto first = steer.steer(pairs);
  EXPECT_EQ(steer.stats().solved, 12u);
  EXPECT_EQ(steer.stats().cacheHits, 0u);
  EXPECT_EQ(steer.cacheSize(), 12u);
  const double solveSeconds = steer.stats().solveSeconds;
  EXPECT_GT(solveSeconds, 0.0);
  const auto second = steer.steer(pairs);
  EXPECT_EQ(steer.stats().solved, 12u);  // nothing new reached the backend
  EXPECT_EQ(steer.stats().cacheHits, 12u);
  EXPECT_EQ(steer.stats().solveSeconds, solveSeconds);
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    expectSameResult(second[i].result, first[i].result, i);
    EXPECT_EQ(second[i].cert.certified, first[i].cert.certified);
  }
  // A repeat within one call is solved once; a pair differing in one bit (-0.0) is new.
  std::vector<PosePair> repeat{pairs[0], pairs[0], {{0, 0, 0}, {10, 0, 0}}, {{0, 0, -0.0}, {10, 0, 0}}};
  steer.resetStats();
  const auto r = steer.steer(repeat);
  EXPECT_EQ(steer.stats().solved, 2u);
  EXPECT_EQ(steer.stats().cacheHits, 2u);
  expectSameResult(r[0].result, r[1].result, 0);
  // -0.0 and 0.0 start headings: the same edge, but the knots keep the start as given.
  EXPECT_TRUE(sameBits(r[2].result.cost, r[3].result.cost));
  EXPECT_TRUE(std::signbit(r[3].trajectory().states[0][2]));
  // Without the cache everything is solved.
  auto cfg = gto::test::testConfig();
  cfg.cache = false;
  BatchSteer uncached(cfg);
  uncached.steer(repeat);
  uncached.steer(repeat);
  EXPECT_EQ(uncached.stats().solved, 8u);
  EXPECT_EQ(uncached.stats().cacheHits, 0u);
  EXPECT_EQ(uncached.cacheSize(), 0u);
  steer.clearCache();
  EXPECT_EQ(steer.cacheSize(), 0u);
}

// warmUp() leaves no trace: counters zero, cache empty, and the next results are a fresh
// BatchSteer's, bit for bit (on the GPU too, where it loads the kernels and sizes buffers).
void expectWarmUpLeavesNoTrace(const gto::steer::BatchSteerConfig& cfg) {
  const auto pairs = randomPairs(30, gto::test::kSteerSeed + 9);
  BatchSteer fresh(cfg);
  const auto ref = fresh.steer(pairs);
  BatchSteer warm(cfg);
  warm.warmUp(100);
  EXPECT_EQ(warm.stats().calls, 0u);
  EXPECT_EQ(warm.stats().solved, 0u);
  EXPECT_EQ(warm.cacheSize(), 0u);
  const auto got = warm.steer(pairs);
  EXPECT_EQ(warm.stats().solved, pairs.size());  // nothing came from a warm-up cache
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    expectSameResult(got[i].result, ref[i].result, i);
    EXPECT_EQ(got[i].cert.certified, ref[i].cert.certified) << i;
    EXPECT_TRUE(sameBits(got[i].cert.minClearance, ref[i].cert.minClearance)) << i;
  }
}

TEST(BatchSteer, WarmUpLeavesNoTrace) {
  const gto::env::Forest2D forest = gto::test::smallForest();
  expectWarmUpLeavesNoTrace(gto::test::testConfig(2.0, &forest));
}

#ifdef GTO_HAVE_CUDA_BACKEND
TEST(BatchSteer, CudaWarmUpLeavesNoTrace) {
  if (gto::CudaBackend::deviceCount() == 0) GTEST_SKIP() << "no CUDA device";
  const gto::env::Forest2D forest = gto::test::smallForest();
  auto cfg = gto::test::testConfig(2.0, &forest);
  cfg.backend = "cuda";
  expectWarmUpLeavesNoTrace(cfg);
}
#endif

TEST(BatchSteer, CacheCapacityBoundsItsSize) {
  auto cfg = gto::test::testConfig();
  cfg.cacheCapacity = 5;
  BatchSteer steer(cfg);
  steer.steer(randomPairs(12, gto::test::kSteerSeed + 3));
  EXPECT_LE(steer.cacheSize(), 5u);
  EXPECT_GE(steer.cacheSize(), 1u);
}

TEST(BatchSteer, BadPoseGetsBadInputAndLeavesTheOthersAlone) {
  BatchSteer steer(gto::test::testConfig());
  auto pairs = randomPairs(3, gto::test::kSteerSeed + 4);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<PosePair> withBad{pairs[0], {{1, nan, 0}, {5, 5, 0}}, pairs[1], {{3, 3, 1}, {3, 3, 1}},
                                {{0, 0, 0}, {std::numeric_limits<double>::infinity(), 0, 0}}, pairs[2]};
  std::vector<SteerEdge> got;
  ASSERT_NO_THROW(got = steer.steer(withBad));
  ASSERT_EQ(got.size(), withBad.size());
  for (std::size_t i : {1u, 3u, 4u}) {
    EXPECT_EQ(got[i].result.status, EdgeStatus::kBadInput) << i;
    EXPECT_FALSE(got[i].result.message.empty()) << i;
    EXPECT_FALSE(got[i].cert.certified) << i;
    EXPECT_FALSE(got[i].cert.boundsMet) << i;
    EXPECT_TRUE(std::isnan(got[i].cert.maxDefect)) << i;
  }
  EXPECT_NE(got[1].result.message.find("not finite"), std::string::npos) << got[1].result.message;
  EXPECT_NE(got[3].result.message.find("start equals goal"), std::string::npos) << got[3].result.message;
  EXPECT_EQ(steer.stats().badInput, 3u);
  EXPECT_EQ(steer.stats().solved, 3u);  // bad edges never reach the backend
  BatchSteer clean(gto::test::testConfig());
  const auto ref = clean.steer(pairs);
  expectSameResult(got[0].result, ref[0].result, 0);
  expectSameResult(got[2].result, ref[1].result, 2);
  expectSameResult(got[5].result, ref[2].result, 5);
}

TEST(BatchSteer, AutoPicksTheBestBackendAndSaysWhyInOneLine) {
  gto::test::ScopedOmplLogLevel info(ompl::msg::LOG_INFO);
  gto::test::CapturingOutputHandler capture;
  ompl::msg::useOutputHandler(&capture);
  auto cfg = gto::test::testConfig();
  cfg.backend = "auto";
  cfg.threads = 2;
  std::unique_ptr<BatchSteer> steer;
  try {
    steer = std::make_unique<BatchSteer>(cfg);
  } catch (...) {
    ompl::msg::restorePreviousOutputHandler();
    throw;
  }
  ompl::msg::restorePreviousOutputHandler();
  bool gpu = false;
#ifdef GTO_HAVE_CUDA_BACKEND
  gpu = gto::CudaBackend::deviceCount() > 0;
#endif
  if (gpu) {
    EXPECT_STREQ(steer->backendName(), "cuda");
  } else {
    EXPECT_STREQ(steer->backendName(), "parallel");
    ASSERT_EQ(capture.lines.size(), 1u);
    EXPECT_NE(capture.lines[0].find("CpuParallel (2 threads)"), std::string::npos) << capture.lines[0];
#ifdef GTO_HAVE_CUDA_BACKEND
    EXPECT_NE(capture.lines[0].find("no usable GPU"), std::string::npos) << capture.lines[0];
#else
    EXPECT_NE(capture.lines[0].find("built without CUDA"), std::string::npos) << capture.lines[0];
#endif
    EXPECT_EQ(steer->backendNote(), capture.lines[0].substr(capture.lines[0].find("auto:")));
  }
  // The fallback gives the serial reference's results, bit for bit.
  const auto pairs = randomPairs(6, gto::test::kSteerSeed + 5);
  const auto got = steer->steer(pairs);
  const auto ref = backendResults(pairs, cfg);
  for (std::size_t i = 0; i < pairs.size(); ++i) expectSameResult(got[i].result, ref[i], i);
}

TEST(BatchSteer, RejectsBadConfigurations) {
  auto bad = [](auto change) {
    auto c = gto::test::testConfig();
    change(c);
    return c;
  };
  using Config = gto::steer::BatchSteerConfig;
  EXPECT_THROW(BatchSteer(bad([](Config& c) { c.backend = "gpu"; })), std::invalid_argument);
  EXPECT_THROW(BatchSteer(bad([](Config& c) { c.car.rho = 0; })), std::invalid_argument);
  EXPECT_THROW(BatchSteer(bad([](Config& c) { c.car.speed = -1; })), std::invalid_argument);
  EXPECT_THROW(BatchSteer(bad([](Config& c) { c.solve.intervals = 1; })), std::invalid_argument);
  EXPECT_THROW(BatchSteer(bad([](Config& c) { c.margin = -0.1; })), std::invalid_argument);
  EXPECT_THROW(BatchSteer(bad([](Config& c) { c.denseStep = std::nan(""); })), std::invalid_argument);
  EXPECT_THROW(BatchSteer(bad([](Config& c) { c.defectTol = -1; })), std::invalid_argument);
  EXPECT_THROW(BatchSteer(bad([](Config& c) { c.cacheCapacity = 0; })), std::invalid_argument);
#ifdef GTO_HAVE_CUDA_BACKEND
  if (gto::CudaBackend::deviceCount() == 0) {
    EXPECT_THROW(BatchSteer(bad([](Config& c) { c.backend = "cuda"; })), std::runtime_error);
  }
#else
  EXPECT_THROW(BatchSteer(bad([](Config& c) { c.backend = "cuda"; })), std::invalid_argument);
#endif
}

TEST(BatchSteer, ConcurrentCallersGetTheSerialResults) {
  // PRM grows its roadmap in a second thread: overlapping batches from two threads share
  // the cache and must see exactly what one thread would.
  BatchSteer steer(gto::test::testConfig());
  const auto pairs = randomPairs(16, gto::test::kSteerSeed + 6);
  const std::vector<PosePair> left(pairs.begin(), pairs.begin() + 12), right(pairs.begin() + 4, pairs.end());
  std::vector<SteerEdge> a, b;
  std::thread t([&] { a = steer.steer(left); });
  b = steer.steer(right);
  t.join();
  const auto ref = backendResults(pairs, gto::test::testConfig());
  for (std::size_t i = 0; i < left.size(); ++i) expectSameResult(a[i].result, ref[i], i);
  for (std::size_t i = 0; i < right.size(); ++i) expectSameResult(b[i].result, ref[i + 4], i + 4);
  const auto s = steer.stats();
  EXPECT_EQ(s.edges, 24u);
  EXPECT_EQ(s.solved + s.cacheHits, 24u);
  EXPECT_GE(s.solved, 16u);  // each pair at least once (overlap solved once or twice)
  EXPECT_EQ(steer.cacheSize(), 16u);
}

TEST(BatchSteer, ConvertsToPathGeometric) {
  BatchSteer steer(gto::test::testConfig());
  const SteerEdge e = steer.steerOne({2, 3, 0.5}, {9, 1, -2.5});
  ASSERT_TRUE(e.cert.certified);
  auto space = std::make_shared<gto::steer::DubinsCarSpace>(2.0);
  ompl::base::RealVectorBounds bounds(2);
  bounds.setLow(-20);
  bounds.setHigh(30);
  space->setBounds(bounds);
  auto si = std::make_shared<ompl::base::SpaceInformation>(space);
  si->setStateValidityChecker([](const ompl::base::State*) { return true; });  // no obstacles here
  si->setup();
  const gto::Trajectory& tr = e.trajectory();
  const double tf = tr.times.back();
  const double dt = 0.1;
  const auto path = gto::steer::toPathGeometric(si, tr, dt);
  ASSERT_EQ(path.getStateCount(), static_cast<std::size_t>(std::ceil(tf / dt)) + 1);
  for (std::size_t k = 0; k < path.getStateCount(); ++k) {
    const double t = std::min(tf, k * dt);
    const auto want = tr.stateAt(t);
    const auto got = gto::steer::DubinsCarSpace::pose(path.getState(k));
    EXPECT_DOUBLE_EQ(got[0], want[0]) << k;
    EXPECT_DOUBLE_EQ(got[1], want[1]) << k;
    EXPECT_NEAR(std::remainder(got[2] - want[2], 2 * M_PI), 0.0, 1e-12) << k;
    EXPECT_TRUE(si->satisfiesBounds(path.getState(k)));
  }
  const auto first = gto::steer::DubinsCarSpace::pose(path.getState(0));
  const auto last = gto::steer::DubinsCarSpace::pose(path.getState(path.getStateCount() - 1));
  EXPECT_DOUBLE_EQ(first[0], 2);
  EXPECT_DOUBLE_EQ(first[1], 3);
  EXPECT_DOUBLE_EQ(last[0], 9);
  EXPECT_DOUBLE_EQ(last[1], 1);
  EXPECT_NEAR(std::remainder(last[2] + 2.5, 2 * M_PI), 0.0, 1e-7);
  // Chord lengths add up to about the optimized cost. (Not path.length(): in the Dubins
  // metric two dense spline states a sub-millimetre off the car model are a loop apart.)
  double chords = 0;
  for (std::size_t k = 0; k + 1 < path.getStateCount(); ++k) {
    const auto p0 = gto::steer::DubinsCarSpace::pose(path.getState(k));
    const auto p1 = gto::steer::DubinsCarSpace::pose(path.getState(k + 1));
    chords += std::hypot(p1[0] - p0[0], p1[1] - p0[1]);
  }
  EXPECT_NEAR(chords, e.result.cost, 1e-3 * e.result.cost);
  const auto byCount = gto::steer::toPathGeometricByCount(si, tr, 7);
  EXPECT_EQ(byCount.getStateCount(), 7u);
  EXPECT_THROW(gto::steer::toPathGeometric(si, tr, 0.0), std::invalid_argument);
  EXPECT_THROW(gto::steer::toPathGeometric(si, tr, 1e-12), std::invalid_argument);
  EXPECT_THROW(gto::steer::toPathGeometricByCount(si, tr, 1), std::invalid_argument);
  EXPECT_THROW(gto::steer::toPathGeometric(si, gto::Trajectory{}, 0.1), std::invalid_argument);
}

}  // namespace
