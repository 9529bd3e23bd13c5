// Batch clearance checks against env::trajectoryClearance, bit for bit: the block check on the
// CPU block runner (forward and reversed thread order, more intervals than threads), the
// host's serial and threaded checkers, and the GPU checker (skips without a GPU). Bad
// trajectories inside a batch get their error and leave the others alone.
#include "gto/env/clearance_batch.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "gto/colloc/backend.h"
#include "gto/colloc/block_exec.h"
#ifdef GTO_HAVE_CUDA_BACKEND
#include "cuda/cuda_clearance.h"
#endif

namespace {

using gto::Trajectory;
using gto::env::BatchClearanceResult;
using gto::env::ClearanceReport;
using gto::env::Forest2D;

Forest2D testForest() {
  gto::env::ForestParams fp;
  fp.seed = 21;
  fp.trees = 150;
  return gto::env::generateForest(fp);
}

/// Solver trajectories of seeded pairs (N = 16 and 45: more intervals than a warp), which
/// cross trees and clear them, plus random wiggly splines with uneven times.
std::vector<Trajectory> testTrajectories() {
  std::vector<Trajectory> out;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> pos(2.0, 98.0), ang(-M_PI, M_PI), u01(0.0, 1.0);
  const std::vector<gto::DubinsCar> cars = {{1.0, 5.0}};
  for (int n : {16, 45}) {
    std::vector<gto::EdgeQuery> qs(20);
    std::uniform_real_distribution<double> near(-12.0, 12.0);
    for (std::size_t k = 0; k < qs.size(); ++k) {
      auto& q = qs[k];
      q.start = {pos(rng), pos(rng), ang(rng)};
      if (k % 2 == 0) {  // long edges cross trees; short ones often clear them
        q.goal = {pos(rng), pos(rng), ang(rng)};
      } else {
        q.goal = {std::min(98.0, std::max(2.0, q.start[0] + near(rng))),
                  std::min(98.0, std::max(2.0, q.start[1] + near(rng))), ang(rng)};
      }
    }
    gto::SolveOptions opt;
    opt.intervals = n;
    opt.starts = 0;
    opt.dubinsWarmStart = true;
    for (auto& r : gto::CpuSerialBackend().solve(qs, cars, opt))
      if (r.trajectory.states.size() >= 2) out.push_back(std::move(r.trajectory));
  }
  for (int k = 0; k < 20; ++k) {
    Trajectory t;
    const int knots = 2 + static_cast<int>(u01(rng) * 70);
    double time = 0;
    for (int i = 0; i < knots; ++i) {
      t.states.push_back({pos(rng), pos(rng), 10 * ang(rng)});  // headings beyond +-pi too
      t.controls.push_back(0);
      t.times.push_back(time);
      time += 0.05 + 3 * u01(rng);
    }
    t.speed = 0.5 + u01(rng);
    out.push_back(std::move(t));
  }
  return out;
}

void expectSame(const ClearanceReport& got, const ClearanceReport& want, const std::string& what) {
  EXPECT_EQ(got.minClearance, want.minClearance) << what;
  EXPECT_EQ(got.timeOfMin, want.timeOfMin) << what;
  EXPECT_EQ(got.collisionFree, want.collisionFree) << what;
  EXPECT_EQ(got.samples, want.samples) << what;
  EXPECT_EQ(got.slack, want.slack) << what;
}

TEST(BatchClearance, FlattenedGridIsTheBruteForceClearance) {
  // flatten() and flatForestView() lay the grid out as the GPU gets it; a slip in an offset
  // (big trees, cell starts, binned trees) would change some sample's nearest tree. Against
  // the brute-force scan of the trees as given, on forests with big trees, trees outside the
  // bounds, duplicates, and none at all.
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<gto::env::Tree> mixed;
  for (int i = 0; i < 400; ++i) mixed.push_back({100 * U(rng), 100 * U(rng), 0.1 + 1.5 * U(rng)});
  mixed.push_back({30, 30, 25});
  mixed.push_back({70, 80, 12});
  mixed.push_back({-50, 50, 3});
  mixed.push_back({70, 80, 12});
  const gto::env::Rect box{0, 0, 100, 100};
  for (const std::vector<gto::env::Tree>& trees : {mixed, std::vector<gto::env::Tree>{}}) {
    const Forest2D f(box, trees);
    const gto::env::FlatForestData flat = gto::env::flatten(f);
    const gto::env::FlatForest view = flat.view();
    std::vector<double> tx, ty, tr;
    for (const auto& t : trees) {
      tx.push_back(t.x);
      ty.push_back(t.y);
      tr.push_back(t.radius);
    }
    const double bounds[4] = {box.xmin, box.ymin, box.xmax, box.ymax};
    if (!trees.empty()) {
      EXPECT_GT(view.grid.bigCount, 0);
      EXPECT_GT(view.grid.binned, 0);
    }
    for (int i = 0; i < 20000; ++i) {
      const double x = -20 + 140 * U(rng), y = -20 + 140 * U(rng);
      const double want =
          gto::env::forestClearance(bounds, tx.data(), ty.data(), tr.data(), static_cast<int>(tx.size()), x, y);
      ASSERT_EQ(gto::env::gridForestClearance(view.bounds, view.grid, x, y), want) << "(" << x << ", " << y << ")";
    }
  }
}

TEST(BatchClearance, BlockCheckOnTheCpuRunnerIsTheHostCheckBitForBit) {
  const Forest2D f = testForest();
  const gto::env::FlatForestData flat = gto::env::flatten(f);
  const std::vector<Trajectory> trs = testTrajectories();
  int collisions = 0, free = 0;
  for (double step : {0.0, 0.3}) {
    for (std::size_t i = 0; i < trs.size(); ++i) {
      const ClearanceReport want = gto::env::trajectoryClearance(f, trs[i], 0.0, step);
      (want.collisionFree ? free : collisions) += 1;
      std::vector<gto::env::PackedInterval> iv;
      gto::env::packIntervals(trs[i], &iv);
      ASSERT_EQ(iv.size(), trs[i].states.size() - 1);
      for (bool reversed : {false, true}) {
        const gto::CpuBlockExec ex(32, reversed);
        std::vector<double> partial(32 * gto::env::kClearanceReduceWidth);
        const auto fold = gto::env::blockTrajectoryClearance(ex, iv.data(), static_cast<int>(iv.size()),
                                                             flat.view(), step > 0 ? step : gto::env::kDefaultClearanceStep,
                                                             partial.data());
        expectSame(gto::env::clearanceReportOf(fold, 0.0), want,
                   "trajectory " + std::to_string(i) + (reversed ? " reversed" : "") + " step " + std::to_string(step));
      }
    }
  }
  EXPECT_GT(collisions, 5);
  EXPECT_GT(free, 5);
}

TEST(BatchClearance, PackingAppendsEachTrajectorysIntervals) {
  // packIntervals appends after what is there the cubic Hermite interval of each pair of knots
  // in Bezier form, written out here from its definition with each knot's own std::cos and
  // std::sin (the packer computes each knot's once and shares it between its two intervals;
  // -ffp-contract=off makes the same operations the same bits), appends nothing for a single
  // pose, and nothing when it rejects a trajectory.
  const std::vector<Trajectory> trs = testTrajectories();
  std::vector<gto::env::PackedInterval> all;
  std::vector<std::size_t> at;
  for (const Trajectory& t : trs) {
    at.push_back(all.size());
    gto::env::packIntervals(t, &all);
  }
  ASSERT_EQ(at.size(), trs.size());
  std::size_t want = 0;
  for (std::size_t i = 0; i < trs.size(); ++i) {
    const Trajectory& t = trs[i];
    ASSERT_EQ(at[i], want) << i;
    want += t.states.size() - 1;
    for (std::size_t k = 0; k + 1 < t.states.size(); ++k) {
      const gto::env::PackedInterval& p = all[at[i] + k];
      const auto &a = t.states[k], &c = t.states[k + 1];
      const double h = t.times[k + 1] - t.times[k], third = h * t.speed / 3.0;
      const double bx[4] = {a[0], a[0] + third * std::cos(a[2]), c[0] - third * std::cos(c[2]), c[0]};
      const double by[4] = {a[1], a[1] + third * std::sin(a[2]), c[1] - third * std::sin(c[2]), c[1]};
      for (int j = 0; j < 4; ++j) {
        ASSERT_EQ(p.bx[j], bx[j]) << i << " " << k << " " << j;
        ASSERT_EQ(p.by[j], by[j]) << i << " " << k << " " << j;
      }
      ASSERT_EQ(p.t0, t.times[k]);
      ASSERT_EQ(p.h, h);
    }
    // Packing alone into a buffer of its own (what the GPU checker does at each offset) gives the same.
    std::vector<gto::env::PackedInterval> alone(t.states.size() - 1);
    gto::env::packIntervalsUnchecked(t, alone.data());
    for (std::size_t k = 0; k < alone.size(); ++k)
      for (int j = 0; j < 4; ++j) {
        ASSERT_EQ(alone[k].bx[j], all[at[i] + k].bx[j]) << i << " " << k;
        ASSERT_EQ(alone[k].by[j], all[at[i] + k].by[j]) << i << " " << k;
      }
  }
  ASSERT_EQ(all.size(), want);
  const std::size_t before = all.size();
  Trajectory single;
  single.states = {{30, 40, 1}};
  single.times = {0};
  single.controls = {0};
  gto::env::packIntervals(single, &all);
  EXPECT_EQ(all.size(), before);
  Trajectory bad = trs[2];
  bad.times.pop_back();
  EXPECT_THROW(gto::env::packIntervals(bad, &all), std::invalid_argument);
  EXPECT_EQ(all.size(), before);
}

/// Checks a batch with bad entries: each bad one has an error naming the problem, the good
/// ones equal the host check.
void expectBatch(gto::env::BatchClearance& checker, const Forest2D& f, const char* what) {
  std::vector<Trajectory> trs = testTrajectories();
  Trajectory nanKnot = trs[3];
  nanKnot.states[2][1] = std::numeric_limits<double>::quiet_NaN();
  Trajectory badTimes = trs[4];
  badTimes.times[3] = badTimes.times[2];
  Trajectory single;
  single.states = {{30, 40, 1}};
  single.times = {0};
  single.controls = {0};
  std::vector<const Trajectory*> ptrs;
  for (const Trajectory& t : trs) ptrs.push_back(&t);
  const std::size_t good = ptrs.size();
  ptrs.insert(ptrs.begin() + 5, &nanKnot);
  ptrs.insert(ptrs.begin() + 9, nullptr);
  ptrs.insert(ptrs.begin() + 12, &badTimes);
  ptrs.push_back(&single);
  for (double margin : {0.0, 0.5}) {
    const std::vector<BatchClearanceResult> got = checker.check(ptrs, margin, 0.0);
    ASSERT_EQ(got.size(), ptrs.size());
    std::size_t checked = 0;
    for (std::size_t i = 0; i < ptrs.size(); ++i) {
      const std::string w = std::string(what) + " entry " + std::to_string(i);
      if (ptrs[i] == nullptr) {
        EXPECT_NE(got[i].error.find("null"), std::string::npos) << w;
      } else if (ptrs[i] == &nanKnot) {
        EXPECT_NE(got[i].error.find("knot 2 is not finite"), std::string::npos) << w << ": " << got[i].error;
      } else if (ptrs[i] == &badTimes) {
        EXPECT_NE(got[i].error.find("times must increase"), std::string::npos) << w << ": " << got[i].error;
      } else {
        EXPECT_TRUE(got[i].error.empty()) << w << ": " << got[i].error;
        expectSame(got[i].report, gto::env::trajectoryClearance(f, *ptrs[i], margin), w);
        ++checked;
      }
    }
    EXPECT_EQ(checked, good + 1);
  }
  EXPECT_THROW(checker.check(ptrs, -1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(checker.check(ptrs, 0.0, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  EXPECT_TRUE(checker.check({}, 0.0, 0.0).empty());
}

TEST(BatchClearance, CpuCheckersSerialAndThreadedWithBadEntries) {
  const Forest2D f = testForest();
  auto serial = gto::env::makeCpuClearance(f, 1);
  auto threaded = gto::env::makeCpuClearance(f, 4);
  EXPECT_STREQ(serial->name(), "serial");
  EXPECT_STREQ(threaded->name(), "parallel");
  expectBatch(*serial, f, "serial");
  expectBatch(*threaded, f, "parallel");
  EXPECT_EQ(serial->deviceSeconds(), 0.0);
  EXPECT_EQ(threaded->deviceSeconds(), 0.0);
}

#ifdef GTO_HAVE_CUDA_BACKEND
/// A larger batch (buffers grow; validation and packing spread over the host's threads) with
/// bad entries in many threads' ranges, twice: every entry the host's check, the same bits
/// both times.
void expectLargeBatch(gto::CudaClearance& gpu, const Forest2D& f, int repeats, const std::string& what) {
  const std::vector<Trajectory> trs = testTrajectories();
  std::vector<ClearanceReport> want;
  for (const Trajectory& t : trs) want.push_back(gto::env::trajectoryClearance(f, t, 0.2));
  Trajectory badKnot = trs[7];
  badKnot.states[1][2] = std::numeric_limits<double>::infinity();
  std::vector<const Trajectory*> ptrs;
  std::vector<int> source;  // index into trs, -1 null, -2 badKnot
  for (int r = 0; r < repeats; ++r) {
    for (std::size_t k = 0; k < trs.size(); ++k) {
      const std::size_t i = ptrs.size();
      const int kind = i % 331 == 17 ? -1 : (i % 257 == 3 ? -2 : static_cast<int>(k));
      ptrs.push_back(kind == -1 ? nullptr : (kind == -2 ? &badKnot : &trs[k]));
      source.push_back(kind);
    }
  }
  const auto a = gpu.check(ptrs, 0.2, 0.0);
  EXPECT_GT(gpu.lastGpuMs(), 0.0) << what;
  const double before = gpu.deviceSeconds();
  EXPECT_GT(before, 0.0) << what;
  const auto b = gpu.check(ptrs, 0.2, 0.0);
  EXPECT_DOUBLE_EQ(gpu.deviceSeconds(), before + 1e-3 * gpu.lastGpuMs()) << what;  // the sum of the calls' times
  ASSERT_EQ(a.size(), ptrs.size());
  ASSERT_EQ(b.size(), ptrs.size());
  for (std::size_t i = 0; i < ptrs.size(); ++i) {
    const std::string w = what + " entry " + std::to_string(i);
    if (source[i] == -1) {
      EXPECT_NE(a[i].error.find("null"), std::string::npos) << w;
    } else if (source[i] == -2) {
      EXPECT_NE(a[i].error.find("knot 1 is not finite"), std::string::npos) << w << ": " << a[i].error;
    } else {
      EXPECT_TRUE(a[i].error.empty()) << w << ": " << a[i].error;
      expectSame(a[i].report, want[std::size_t(source[i])], w);
    }
    EXPECT_EQ(a[i].error, b[i].error) << w;
    expectSame(a[i].report, b[i].report, w + " repeated");
  }
}

TEST(BatchClearance, CudaCheckerIsTheHostCheckBitForBit) {
  if (gto::CudaBackend::deviceCount() == 0) GTEST_SKIP() << "no CUDA device";
  const Forest2D f = testForest();
  gto::CudaClearance gpu(f);
  EXPECT_STREQ(gpu.name(), "cuda");
  expectBatch(gpu, f, "cuda");
  EXPECT_EQ(gpu.lastGpuMs(), 0.0);  // the last call of expectBatch was empty: nothing ran
  // 50 copies of the test set: about 3,000 trajectories, 97,000 intervals.
  expectLargeBatch(gpu, f, 50, "large");
}

TEST(BatchClearance, CudaCheckerWithoutGpuSaysSo) {
  if (gto::CudaBackend::deviceCount() > 0) GTEST_SKIP() << "a CUDA device is present";
  const Forest2D f = testForest();
  try {
    gto::CudaClearance gpu(f);
    FAIL() << "constructed without a GPU";
  } catch (const gto::CudaUnavailable& e) {
    EXPECT_NE(std::string(e.what()).find("CUDA clearance"), std::string::npos) << e.what();
  }
}
#endif

}  // namespace
