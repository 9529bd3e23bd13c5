// The host's batch checker, and the packing the block check (CPU runner or GPU) starts from.
#include "gto/env/clearance_batch.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace gto::env {

FlatForestData flatten(const Forest2D& forest) {
  FlatForestData d;
  const Rect& b = forest.bounds();
  d.bounds = {b.xmin, b.ymin, b.xmax, b.ymax};
  const ForestGridView g = forest.grid();
  d.shape = g;
  const std::size_t big = static_cast<std::size_t>(g.bigCount);
  const std::size_t cells = g.nx > 0 && g.ny > 0 ? static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny) : 0;
  const std::size_t binned = cells > 0 ? static_cast<std::size_t>(g.binned) : 0;
  for (const double* a : {g.bigX, g.bigY, g.bigR}) d.reals.insert(d.reals.end(), a, a + big);
  for (const double* a : {g.cellX, g.cellY, g.cellR}) d.reals.insert(d.reals.end(), a, a + binned);
  d.ints.insert(d.ints.end(), g.bigIndex, g.bigIndex + big);
  if (cells > 0) d.ints.insert(d.ints.end(), g.cellStart, g.cellStart + cells + 1);
  d.ints.insert(d.ints.end(), g.cellIndex, g.cellIndex + binned);
  if (cells == 0) {
    d.shape.nx = d.shape.ny = 0;
    d.shape.binned = 0;
  }
  return d;
}

FlatForest flatForestView(const ForestGridView& shape, const double* bounds, const double* reals, const int* ints) {
  FlatForest f;
  f.bounds = bounds;
  f.grid = shape;
  ForestGridView& g = f.grid;
  const std::size_t big = static_cast<std::size_t>(shape.bigCount);
  const std::size_t cells = shape.nx > 0 ? static_cast<std::size_t>(shape.nx) * static_cast<std::size_t>(shape.ny) : 0;
  g.bigX = reals;
  g.bigY = reals + big;
  g.bigR = reals + 2 * big;
  g.bigIndex = ints;
  if (cells > 0) {
    g.cellStart = ints + big;
    const std::size_t binned = static_cast<std::size_t>(shape.binned);
    g.cellX = reals + 3 * big;
    g.cellY = reals + 3 * big + binned;
    g.cellR = reals + 3 * big + 2 * binned;
    g.cellIndex = ints + big + cells + 1;
  } else {
    g.cellStart = nullptr;
    g.cellX = g.cellY = g.cellR = nullptr;
    g.cellIndex = nullptr;
  }
  return f;
}

FlatForest FlatForestData::view() const { return flatForestView(shape, bounds.data(), reals.data(), ints.data()); }

void packIntervals(const Trajectory& trajectory, std::vector<PackedInterval>* out) {
  checkClearanceInput(trajectory, 0.0, 0.0);
  if (trajectory.states.size() < 2) return;
  const std::size_t at = out->size();
  out->resize(at + trajectory.states.size() - 1);
  packIntervalsUnchecked(trajectory, out->data() + at);
}

void packIntervalsUnchecked(const Trajectory& trajectory, PackedInterval* out) {
  const auto& st = trajectory.states;
  // Each knot's cosine and sine once: an inner knot ends one interval and starts the next.
  double c0 = std::cos(st[0][2]), s0 = std::sin(st[0][2]);
  for (std::size_t i = 0; i + 1 < st.size(); ++i) {
    PackedInterval& p = out[i];
    p.t0 = trajectory.times[i];
    p.h = trajectory.times[i + 1] - trajectory.times[i];
    const auto &a = st[i], &c = st[i + 1];
    const double c1 = std::cos(c[2]), s1 = std::sin(c[2]);
    hermiteBezierCS(a[0], a[1], c0, s0, c[0], c[1], c1, s1, p.h * trajectory.speed, p.bx, p.by);
    c0 = c1;
    s0 = s1;
  }
}

void checkBatchClearanceArgs(double margin, double maxStep) {
  if (!(margin >= 0) || !std::isfinite(margin))
    throw std::invalid_argument("BatchClearance: margin must be >= 0 and finite");
  if (!(maxStep >= 0) || !std::isfinite(maxStep))
    throw std::invalid_argument("BatchClearance: maxStep must be >= 0 and finite (0: default)");
}

ClearanceReport clearanceReportOf(const Vector<double, kClearanceReduceWidth>& fold, double margin) {
  ClearanceReport r;
  r.minClearance = fold[0];
  r.timeOfMin = fold[2];
  r.slack = fold[3];
  r.samples = static_cast<std::int64_t>(fold[4]);
  r.collisionFree = r.minClearance >= margin;
  return r;
}

namespace {

class CpuClearance final : public BatchClearance {
 public:
  CpuClearance(const Forest2D& forest, unsigned threads)
      : forest_(forest), threads_(threads == 0 ? std::max(1u, std::thread::hardware_concurrency()) : threads) {}

  const char* name() const override { return threads_ > 1 ? "parallel" : "serial"; }

  std::vector<BatchClearanceResult> check(Span<const Trajectory* const> trajectories, double margin,
                                          double maxStep) override {
    checkBatchClearanceArgs(margin, maxStep);
    const std::size_t n = trajectories.size();
    std::vector<BatchClearanceResult> out(n);
    auto one = [&](std::size_t i) {
      if (trajectories[i] == nullptr) {
        out[i].error = "BatchClearance: null trajectory";
        return;
      }
      try {
        out[i].report = trajectoryClearance(forest_, *trajectories[i], margin, maxStep);
      } catch (const std::invalid_argument& e) {
        out[i].error = e.what();
      }
    };
    // Threads only pay for a few dozen trajectories each (a check is ~10-100 us).
    const std::size_t useful = std::min<std::size_t>(threads_, n / 16 + 1);
    if (useful <= 1) {
      for (std::size_t i = 0; i < n; ++i) one(i);
      return out;
    }
    std::atomic<std::size_t> next{0};
    auto work = [&] {
      for (std::size_t i = next.fetch_add(1); i < n; i = next.fetch_add(1)) one(i);
    };
    std::vector<std::thread> pool;
    pool.reserve(useful - 1);
    for (std::size_t t = 1; t < useful; ++t) pool.emplace_back(work);
    work();
    for (std::thread& th : pool) th.join();
    return out;
  }

 private:
  const Forest2D& forest_;
  unsigned threads_;
};

}  // namespace

std::unique_ptr<BatchClearance> makeCpuClearance(const Forest2D& forest, unsigned threads) {
  return std::make_unique<CpuClearance>(forest, threads);
}

}  // namespace gto::env
