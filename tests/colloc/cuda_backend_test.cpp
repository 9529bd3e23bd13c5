// The CUDA backend against the CPU serial reference: same statuses, double costs within
// 1e-9 relative and float within 1e-4, bit-identical across runs; the optimality test of
// the CPU solver through the GPU; bad edges inside a batch; N above the shared-memory
// limit; a batch of 10^6 edges through the chunked pipeline. Skips without a GPU, except
// the test that constructing the backend without one says so.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "colloc/optimality_check.h"
#include "colloc/test_pairs.h"
#include "cuda/cuda_backend.h"
#include "cuda/dubins_kernel.h"
#include "cuda/grow_buffer.h"
#include "gto/colloc/dubins_edge.h"
#include "gto/colloc/backend.h"

namespace {

using gto::EdgeQuery;
using gto::EdgeResult;
using gto::EdgeStatus;

#define GTO_REQUIRE_GPU()                                                       \
  do {                                                                          \
    if (gto::CudaBackend::deviceCount() == 0) GTEST_SKIP() << "no CUDA device"; \
  } while (0)

const std::vector<gto::DubinsCar> kCars{{1.5, 2.0}, {1.0, 1.0}};

/// Same status everywhere; converged costs within rel; iterations reported alike.
void expectAgree(const std::vector<EdgeResult>& gpu, const std::vector<EdgeResult>& cpu, double rel,
                 const std::string& what) {
  ASSERT_EQ(gpu.size(), cpu.size());
  int same = 0;
  for (std::size_t i = 0; i < gpu.size(); ++i) {
    ASSERT_EQ(gpu[i].status, cpu[i].status) << what << " edge " << i << ": " << gpu[i].message << " / "
                                             << cpu[i].message;
    if (gpu[i].status != EdgeStatus::kConverged) continue;
    EXPECT_NEAR(gpu[i].cost, cpu[i].cost, rel * cpu[i].cost) << what << " edge " << i;
    EXPECT_LE(gpu[i].maxDefect, 10 * std::max(cpu[i].maxDefect, 1e-9)) << what << " edge " << i;
    same += gpu[i].iterations == cpu[i].iterations;
  }
  std::printf("%s: %zu edges agree; same iteration count on %d\n", what.c_str(), gpu.size(), same);
}

void expectBitIdentical(const std::vector<EdgeResult>& a, const std::vector<EdgeResult>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].status, b[i].status) << i;
    EXPECT_EQ(a[i].cost, b[i].cost) << i;
    EXPECT_EQ(a[i].tf, b[i].tf) << i;
    EXPECT_EQ(a[i].totalIterations, b[i].totalIterations) << i;
    EXPECT_EQ(a[i].trajectory.controls, b[i].trajectory.controls) << i;
  }
}

TEST(CudaBackend, WithoutGpuConstructionSaysSo) {
  if (gto::CudaBackend::deviceCount() > 0) GTEST_SKIP() << "a CUDA device is present";
  try {
    gto::CudaBackend b;
    FAIL() << "constructed without a device";
  } catch (const gto::CudaUnavailable& e) {
    EXPECT_NE(std::string(e.what()).find("CUDA"), std::string::npos) << e.what();
  }
}

TEST(CudaBackend, AgreesWithCpuSerialAndRepeatsBitForBit) {
  GTO_REQUIRE_GPU();
  gto::CudaBackend gpu;
  gto::CpuParallelBackend cpu;  // bit-identical to CpuSerial (tested), faster
  std::printf("device: %s\n", gpu.deviceName().c_str());
  auto qs = gto::test::randomPairs(60, 4242u, 2.0);
  for (std::size_t i = 0; i < qs.size(); i += 3) qs[i].car = 1;
  for (int n : {8, 32, 37, 200}) {
    for (auto prec : {gto::Precision::kDouble, gto::Precision::kFloat}) {
      gto::SolveOptions opt;
      opt.intervals = n;
      opt.precision = prec;
      const bool isFloat = prec == gto::Precision::kFloat;
      const auto info = gpu.kernelInfo(opt);
      std::printf("N = %d %s: %d threads, %zu B workspace (%s), %d blocks/SM, %d registers, %zu B local\n", n,
                  isFloat ? "float" : "double", info.threads, info.workBytes,
                  info.sharedWorkspace ? "shared" : "global", info.blocksPerSm, info.registers, info.localBytes);
      const auto a = gpu.solve(qs, kCars, opt);
      const auto b = gpu.solve(qs, kCars, opt);
      const auto ref = cpu.solve(qs, kCars, opt);
      expectAgree(a, ref, isFloat ? 1e-4 : 1e-9, "N = " + std::to_string(n) + (isFloat ? " float" : " double"));
      expectBitIdentical(a, b);
    }
  }
}

// Two backends in one process share the kernel and its shared-memory limit: a backend whose
// cached launch shape needs more than another backend set since must still launch (and the
// answers stay those of a backend alone).
TEST(CudaBackend, TwoBackendsWithDifferentNShareTheKernel) {
  GTO_REQUIRE_GPU();
  gto::CudaBackend big, small;
  const auto qs = gto::test::randomPairs(20, 99u, 2.0);
  gto::SolveOptions wide, narrow;
  wide.intervals = 64;
  narrow.intervals = 8;
  for (gto::SolveOptions* o : {&wide, &narrow}) o->precision = gto::Precision::kFloat;
  ASSERT_TRUE(big.kernelInfo(wide).sharedWorkspace);
  ASSERT_GT(big.kernelInfo(wide).workBytes, small.kernelInfo(narrow).workBytes);
  const auto first = big.solve(qs, kCars, wide);
  const auto firstNarrow = small.solve(qs, kCars, narrow);  // the kernel's limit is now the narrow shape's
  const auto again = big.solve(qs, kCars, wide);
  expectBitIdentical(first, again);
  // And from two threads at once, each on its own backend.
  std::vector<EdgeResult> lastWide, lastNarrow;
  std::thread other([&] {
    for (int rep = 0; rep < 20; ++rep) lastNarrow = small.solve(qs, kCars, narrow);
  });
  for (int rep = 0; rep < 20; ++rep) lastWide = big.solve(qs, kCars, wide);
  other.join();
  expectBitIdentical(first, lastWide);
  expectBitIdentical(firstNarrow, lastNarrow);
}

// The workspace forced into global memory at N where it fits in shared memory: the same
// algorithm on the same layout, so the answers are those of the shared-memory launch bit for
// bit. In double the same kernel runs, and registers then bound the resident blocks, so there
// are at least as many; float runs its shared-only kernel in shared memory, with fewer
// registers than the one that takes either. A backend on another thread keeps launching with
// its workspace in shared memory meanwhile (the kernel's carveout and limit are set per launch).
TEST(CudaBackend, GlobalWorkspaceOnRequestIsBitIdentical) {
  GTO_REQUIRE_GPU();
  gto::CudaBackend shared, global;
  gto::CpuParallelBackend cpu;
  global.setGlobalWorkspace(true);
  auto qs = gto::test::randomPairs(40, 777u, 2.0);
  for (std::size_t i = 0; i < qs.size(); i += 4) qs[i].car = 1;
  for (int n : {16, 33}) {
    for (auto prec : {gto::Precision::kFloat, gto::Precision::kDouble}) {
      gto::SolveOptions opt;
      opt.intervals = n;
      opt.precision = prec;
      opt.starts = 2;
      opt.dubinsWarmStart = true;
      const auto si = shared.kernelInfo(opt), gi = global.kernelInfo(opt);
      ASSERT_TRUE(si.sharedWorkspace) << n;
      ASSERT_FALSE(gi.sharedWorkspace) << n;
      EXPECT_EQ(si.workBytes, gi.workBytes);
      if (prec == gto::Precision::kDouble) {
        EXPECT_GE(gi.blocksPerSm, si.blocksPerSm) << n;
        EXPECT_EQ(gi.registers, si.registers) << n;
      } else {
        EXPECT_LT(si.registers, gi.registers) << n;
      }
      std::printf("N = %d %s: %d blocks/SM with the workspace in shared memory, %d in global memory\n", n,
                  prec == gto::Precision::kFloat ? "float" : "double", si.blocksPerSm, gi.blocksPerSm);
      const auto a = shared.solve(qs, kCars, opt);
      std::vector<EdgeResult> b;
      std::thread other([&] { b = global.solve(qs, kCars, opt); });
      const auto c = shared.solve(qs, kCars, opt);
      other.join();
      expectBitIdentical(a, b);
      expectBitIdentical(a, c);
      // And against the CPU, independently of both GPU placements.
      expectAgree(b, cpu.solve(qs, kCars, opt), prec == gto::Precision::kFloat ? 1e-4 : 1e-9,
                  "global workspace N = " + std::to_string(n));
      int converged = 0;
      for (const auto& r : b) converged += r.status == EdgeStatus::kConverged;
      EXPECT_GE(converged, int(qs.size()) * 9 / 10);  // real answers, not a shared failure
    }
  }
  global.setGlobalWorkspace(false);
  gto::SolveOptions opt;
  opt.intervals = 16;
  EXPECT_TRUE(global.kernelInfo(opt).sharedWorkspace);
}

// Float's kernel with its workspace in shared memory addresses only shared memory: 216
// registers instead of 254 (no 64-bit generic pointers), and no stack frame. Its compact
// workspace gives a block more per SM where shared memory is the bound: at N = 37, 6 instead of
// 5 on an H100 or H200 (228 KB of shared memory an SM); at N = 32 registers keep it at 8 (two
// warps a scheduler from 169 registers up).
TEST(CudaBackend, FloatSharedKernelAndCompactWorkspace) {
  GTO_REQUIRE_GPU();
  gto::CudaBackend gpu;
  const std::string name = gpu.deviceName();
  const bool hopper = name.find("H100") != std::string::npos || name.find("H200") != std::string::npos;
  for (int n : {32, 37}) {
    gto::SolveOptions opt;
    opt.intervals = n;
    opt.precision = gto::Precision::kFloat;
    opt.starts = 0;
    opt.dubinsWarmStart = true;
    const auto info = gpu.kernelInfo(opt);
    std::printf("%s, N = %d float: %d registers, %zu B workspace, %d blocks/SM\n", name.c_str(), n, info.registers,
                info.workBytes, info.blocksPerSm);
    EXPECT_TRUE(info.sharedWorkspace) << n;
    EXPECT_EQ(info.localBytes, 0u) << n;
    EXPECT_LE(info.registers, 224) << n;
    if (hopper) {
      EXPECT_EQ(info.blocksPerSm, n == 32 ? 8 : 6) << n;
    }
  }
  if (!hopper) GTEST_SKIP() << "blocks per SM checked on an H100 or H200 only, not on " << name;
}

// Small enough for compute-sanitizer's memcheck, racecheck and synccheck: odd N with fewer
// knots than threads and more, float and double, and the global-memory workspace.
TEST(CudaBackend, SmallBatchForSanitizers) {
  GTO_REQUIRE_GPU();
  gto::CudaBackend gpu;
  gto::CpuSerialBackend cpu;
  const auto qs = gto::test::randomPairs(3, 17u, 2.0);
  for (int n : {9, 71, 1024}) {
    for (auto prec : {gto::Precision::kDouble, gto::Precision::kFloat}) {
      gto::SolveOptions opt;
      opt.intervals = n;
      opt.starts = n > 100 ? 1 : 3;
      opt.precision = prec;
      const bool isFloat = prec == gto::Precision::kFloat;
      expectAgree(gpu.solve(qs, kCars, opt), cpu.solve(qs, kCars, opt), isFloat ? 1e-4 : 1e-9,
                  "sanitizer batch N = " + std::to_string(n) + (isFloat ? " float" : " double"));
    }
  }
}

TEST(CudaBackend, GlobalWorkspaceAtLargeNGradedMeshAndChordCost) {
  GTO_REQUIRE_GPU();
  gto::CudaBackend gpu;
  gto::CpuParallelBackend cpu;
  const auto qs = gto::test::randomPairs(8, 31u, 2.0);
  gto::SolveOptions opt;
  opt.intervals = 1024;
  opt.starts = 2;
  const auto info = gpu.kernelInfo(opt);
  EXPECT_FALSE(info.sharedWorkspace) << info.workBytes << " B fit in shared memory: the global path is untested";
  expectAgree(gpu.solve(qs, kCars, opt), cpu.solve(qs, kCars, opt), 1e-9, "N = 1024");
  gto::SolveOptions graded;
  graded.intervals = 30;
  graded.cost = gto::CostKind::kChordLength;
  for (int j = 0; j < graded.intervals; ++j) graded.intervalFractions.push_back(1.0 + 0.5 * std::sin(0.7 * j));
  expectAgree(gpu.solve(qs, kCars, graded), cpu.solve(qs, kCars, graded), 1e-9, "graded chord");
}

TEST(CudaBackend, DubinsOptimalityThousandPairs) {
  GTO_REQUIRE_GPU();
  gto::CudaBackend gpu;
  gto::test::checkOptimality(gpu, 1000);
}

TEST(CudaBackend, BadInputInsideABatchLeavesTheOthersAlone) {
  GTO_REQUIRE_GPU();
  gto::CudaBackend gpu;
  const auto good = gto::test::randomPairs(10, 8u, 2.0);
  std::vector<EdgeQuery> mixed;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < good.size(); ++i) {
    mixed.push_back(good[i]);
    EdgeQuery bad = good[i];
    if (i % 3 == 0) bad.start[1] = nan;
    if (i % 3 == 1) bad.goal = bad.start;
    if (i % 3 == 2) bad.car = 7;
    mixed.push_back(bad);
  }
  gto::SolveOptions opt;
  opt.intervals = 32;
  const auto alone = gpu.solve(good, kCars, opt);
  const auto res = gpu.solve(mixed, kCars, opt);
  for (std::size_t i = 0; i < good.size(); ++i) {
    EXPECT_EQ(res[2 * i + 1].status, EdgeStatus::kBadInput) << i;
    EXPECT_FALSE(res[2 * i + 1].message.empty());
    EXPECT_EQ(res[2 * i].status, alone[i].status);
    EXPECT_EQ(res[2 * i].cost, alone[i].cost) << i;
    EXPECT_EQ(res[2 * i].trajectory.controls, alone[i].trajectory.controls) << i;
  }
  // Only bad edges, and an empty batch.
  const std::vector<EdgeQuery> onlyBad{mixed[1], mixed[3]};
  for (const auto& r : gpu.solve(onlyBad, kCars, opt)) EXPECT_EQ(r.status, EdgeStatus::kBadInput);
  EXPECT_TRUE(gpu.solve(std::vector<EdgeQuery>{}, kCars, opt).empty());
  EXPECT_THROW(gpu.solve(good, std::vector<gto::DubinsCar>{}, opt), std::invalid_argument);
  opt.intervals = 1;
  EXPECT_THROW(gpu.solve(good, kCars, opt), std::invalid_argument);
}

TEST(CudaBackend, SmallChunksPipelineAndAsyncSubmit) {
  GTO_REQUIRE_GPU();
  gto::CudaBackend gpu;
  const auto qs = gto::test::randomPairs(50, 5u, 2.0);
  gto::SolveOptions opt;
  opt.intervals = 24;
  gpu.setChunkStarts(std::size_t(1) << 20);  // the whole batch in one chunk
  const auto whole = gpu.solve(qs, kCars, opt);
  gpu.setChunkStarts(0);  // the default: one chunk here (at most 1,024 edges' starts)
  expectBitIdentical(gpu.solve(qs, kCars, opt), whole);
  gpu.setChunkStarts(100);  // 14 edges (98 starts) a chunk: four chunks, one a stream
  expectBitIdentical(gpu.solve(qs, kCars, opt), whole);
  gpu.setChunkStarts(10);  // one edge (7 starts) a chunk: 50 chunks over the four streams
  expectBitIdentical(gpu.solve(qs, kCars, opt), whole);
  gpu.setChunkStarts(0);
  auto future = gpu.submit(qs, kCars, opt);
  expectBitIdentical(future.get(), whole);
}

/// Copies v to a device buffer of its own.
template <typename V>
void upload(gto::cuda::DeviceBuffer& d, const std::vector<V>& v) {
  d.reserve(v.size() * sizeof(V));
  ASSERT_EQ(cudaMemcpy(d.data(), v.data(), v.size() * sizeof(V), cudaMemcpyHostToDevice), cudaSuccess);
}

/// Copies a device buffer back into v (v.size() elements).
template <typename V>
void download(std::vector<V>& v, const gto::cuda::DeviceBuffer& d) {
  ASSERT_EQ(cudaMemcpy(v.data(), d.data(), v.size() * sizeof(V), cudaMemcpyDeviceToHost), cudaSuccess);
}

// The device's parts of the host code, bit for bit: the warm starts' knots sampled on the
// device are buildEdgeStart's (the other starts' knots, the host's, untouched), and the defect
// maxima that the solve kernel computes at its end give the maxDefect of the host's walk along
// the knots it returns (here the starts' own, which have real defects, one with a NaN; at N =
// 200 a block has several warps).
template <typename T>
void warmKnotsAndDefectsOnTheDevice(int n, bool graded) {
  auto qs = gto::test::randomPairs(300, 99u + unsigned(n), 2.0);
  for (std::size_t i = 0; i < qs.size(); i += 3) qs[i].car = 1;
  gto::SolveOptions opt;
  opt.intervals = n;
  opt.starts = 1;  // a pattern start (host knots) and the warm start (device knots) an edge
  opt.dubinsWarmStart = true;
  if (graded)
    for (int j = 0; j < n; ++j) opt.intervalFractions.push_back(std::pow(1.05, j));
  const std::vector<T> frac = gto::edgeKnotFractions<T>(opt), scale = gto::edgeMeshScales<T>(opt);
  const std::size_t knots = std::size_t(n) + 1;
  std::vector<gto::cuda::DubinsKernelProblem<T>> probs;
  std::vector<gto::Vector<T, 4>> w, ref;
  std::vector<std::size_t> edgeOf;
  for (std::size_t i = 0; i < qs.size(); ++i) {
    for (int s = 0; s < gto::edgeStartCount(qs[i], opt); ++s) {
      gto::cuda::DubinsKernelProblem<T> pr{};
      w.resize(w.size() + knots, gto::Vector<T, 4>(T(-7), T(-7), T(-7), T(-7)));
      pr.warm = gto::buildEdgeStartParts(qs[i], kCars[qs[i].car], opt, s, frac.data(), &pr.head, &pr.warmPath,
                                         w.data() + w.size() - knots);
      probs.push_back(pr);
      gto::DubinsNlp<T> nlp;
      gto::DubinsPoint<T> x;
      gto::buildEdgeStart(qs[i], kCars[qs[i].car], opt, s, &nlp, &x);
      ref.insert(ref.end(), x.w.begin(), x.w.end());
      edgeOf.push_back(i);
    }
  }
  gto::cuda::DeviceBuffer dProb, dW, dFrac, dScale;
  upload(dProb, probs);
  upload(dW, w);
  upload(dFrac, frac);
  if (!scale.empty()) upload(dScale, scale);
  gto::cuda::DubinsKernelArgs<T> a;
  a.n = n;
  a.count = int(probs.size());
  a.problems = reinterpret_cast<const gto::cuda::DubinsKernelProblem<T>*>(dProb.data());
  a.scale = scale.empty() ? nullptr : reinterpret_cast<const T*>(dScale.data());
  auto* dKnots = reinterpret_cast<gto::Vector<T, 4>*>(dW.data());
  gto::cuda::launchDubinsWarmKnots<T>(a, reinterpret_cast<const T*>(dFrac.data()), dKnots, nullptr);
  ASSERT_EQ(cudaDeviceSynchronize(), cudaSuccess);
  std::vector<gto::Vector<T, 4>> got(w.size());
  download(got, dW);
  for (std::size_t k = 0; k < got.size(); ++k)
    for (int c = 0; c < 4; ++c)
      ASSERT_EQ(std::memcmp(&got[k][c], &ref[k][c], sizeof(T)), 0)
          << "n " << n << " problem " << k / knots << " knot " << k % knots << ": " << got[k][c] << " vs " << ref[k][c];
  // The solve kernel's defects, of the knots it returns, stopped before its first step
  // (maxIterations 0): these are the starts' own knots (with real defects), one of problem 5's
  // not a number. Its flags say every problem is there.
  ref[5 * knots + knots / 2][0] = std::numeric_limits<T>::quiet_NaN();
  upload(dW, ref);
  gto::DubinsBlockOptions<T> bopt = gto::dubinsBlockOptions<T>(opt);
  bopt.maxIterations = 0;
  a.opt = bopt;
  a.cost = opt.cost;
  a.wIn = dKnots;
  gto::cuda::DeviceBuffer dOut, dRes, dDef, dDone, dWork;
  dOut.reserve(ref.size() * sizeof(gto::Vector<T, 4>));
  dRes.reserve(probs.size() * sizeof(gto::DubinsBlockResult<T>));
  dDef.reserve(probs.size() * sizeof(gto::DubinsDefectMax));
  dDone.reserve(probs.size() * sizeof(unsigned long long));
  ASSERT_EQ(cudaMemset(dDone.data(), 0, probs.size() * sizeof(unsigned long long)), cudaSuccess);
  a.wOut = reinterpret_cast<gto::Vector<T, 4>*>(dOut.data());
  a.results = reinterpret_cast<gto::DubinsBlockResult<T>*>(dRes.data());
  // The graded case in the global workspace: fewer blocks than problems, each taking several.
  const gto::cuda::DubinsKernelShape shape = gto::cuda::dubinsKernelShape<T>(n, bopt.filterCap, 0, graded);
  if (!shape.shared) {
    dWork.reserve(probs.size() * shape.workBytes);
    a.globalWork = dWork.data();
    a.slotBytes = shape.workBytes;
  }
  gto::cuda::DubinsKernelReport report;
  report.defects = reinterpret_cast<gto::DubinsDefectMax*>(dDef.data());
  report.done = reinterpret_cast<unsigned long long*>(dDone.data());
  report.epoch = 77;
  gto::cuda::launchDubinsKernel<T>(a, shape, nullptr, report);
  ASSERT_EQ(cudaDeviceSynchronize(), cudaSuccess);
  std::vector<gto::Vector<T, 4>> kernelW(ref.size());
  std::vector<gto::DubinsBlockResult<T>> kernelRes(probs.size());
  std::vector<gto::DubinsDefectMax> defects(probs.size());
  std::vector<unsigned long long> flags(probs.size());
  download(kernelW, dOut);
  download(kernelRes, dRes);
  download(defects, dDef);
  download(flags, dDone);
  int positive = 0;
  for (std::size_t p = 0; p < probs.size(); ++p) {
    ASSERT_EQ(flags[p], 77u) << "n " << n << " problem " << p;
    EXPECT_EQ(kernelRes[p].iterations, 0);
    const gto::EdgeQuery& q = qs[edgeOf[p]];
    gto::SolveOptions one = opt;  // problem p as its edge's only start
    one.starts = 0;
    auto from = [&](bool given) {
      return gto::solveDubinsEdgeFrom<T>(q, kCars, one, [&](int, const gto::DubinsNlp<T>&, gto::DubinsPoint<T>& x) {
        x.w.assign(kernelW.begin() + std::ptrdiff_t(p * knots), kernelW.begin() + std::ptrdiff_t((p + 1) * knots));
        x.h = kernelRes[p].h;
        gto::DubinsSolveReport rep;
        rep.status = gto::EdgeStatus::kConverged;
        if (given) rep.defects = defects[p];
        return rep;
      });
    };
    const EdgeResult host = from(false), device = from(true);
    ASSERT_EQ(std::memcmp(&host.maxDefect, &device.maxDefect, sizeof(double)), 0)
        << "n " << n << " problem " << p << ": " << host.maxDefect << " vs " << device.maxDefect;
    EXPECT_TRUE(std::isfinite(device.maxDefect));
    positive += device.maxDefect > 0;
  }
  EXPECT_GT(positive, int(probs.size()) / 2) << "the guesses' defects are real";
  EXPECT_TRUE(std::isnan(kernelW[5 * knots + knots / 2][0])) << "the kernel returned what it read";
}

TEST(CudaBackend, WarmKnotsAndDefectsOnTheDeviceAreTheHosts) {
  GTO_REQUIRE_GPU();
  ASSERT_EQ(cudaSetDevice(0), cudaSuccess);
  for (int n : {8, 32, 200}) {
    warmKnotsAndDefectsOnTheDevice<float>(n, false);
    warmKnotsAndDefectsOnTheDevice<double>(n, false);
  }
  warmKnotsAndDefectsOnTheDevice<float>(37, true);
  warmKnotsAndDefectsOnTheDevice<double>(37, true);
}

// Edges with a user guess (knots written by the host) among warm-start edges (knots sampled on
// the device) in one batch: the CPU's answers, and the same bits when the chunks hold guesses
// only, warm starts only, or both.
TEST(CudaBackend, UserGuessesAmongWarmStarts) {
  GTO_REQUIRE_GPU();
  gto::CudaBackend gpu;
  gto::CpuParallelBackend cpu;
  auto qs = gto::test::randomPairs(60, 31u, 2.0);
  for (std::size_t i = 0; i < qs.size(); i += 3) qs[i].car = 1;
  gto::SolveOptions seedOpt;
  seedOpt.intervals = 16;
  const auto seeds = cpu.solve(qs, kCars, seedOpt);  // real trajectories as the guesses
  for (std::size_t i = 0; i < 20; ++i) {
    ASSERT_EQ(seeds[i].status, EdgeStatus::kConverged) << i;
    qs[i].guess = &seeds[i].trajectory;  // edges 0-19 guessed, 20-59 warm
  }
  for (auto prec : {gto::Precision::kDouble, gto::Precision::kFloat}) {
    gto::SolveOptions opt;
    opt.intervals = 24;
    opt.starts = 0;
    opt.dubinsWarmStart = true;
    opt.precision = prec;
    const bool isFloat = prec == gto::Precision::kFloat;
    const auto whole = gpu.solve(qs, kCars, opt);
    expectAgree(whole, cpu.solve(qs, kCars, opt), isFloat ? 1e-4 : 1e-9,
                std::string("user guesses among warm starts, ") + (isFloat ? "float" : "double"));
    gpu.setChunkStarts(9);  // nine edges a chunk: guesses only, then both (18-26), then warm only
    expectBitIdentical(gpu.solve(qs, kCars, opt), whole);
    gpu.setChunkStarts(0);
  }
}

TEST(CudaBackend, MillionEdgeBatchIsChunkedAndCorrect) {
  GTO_REQUIRE_GPU();
  gto::CudaBackend gpu;
  const int count = 1000000;
  const auto qs = gto::test::randomPairs(count, 1234567u, 2.0);
  gto::SolveOptions opt;
  opt.intervals = 16;
  opt.starts = 1;
  const auto t0 = std::chrono::steady_clock::now();
  const auto res = gpu.solve(qs, kCars, opt);
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(res.size(), std::size_t(count));
  int converged = 0;
  for (const auto& r : res) converged += r.status == EdgeStatus::kConverged;
  std::printf("10^6 edges, N = 16, one start: %d converged, %.2f s end to end\n", converged, sec);
  // Every status is a real one; a sample against the CPU reference.
  std::vector<EdgeQuery> sample;
  std::vector<EdgeResult> gpuSample;
  std::mt19937 rng(3);
  for (int i = 0; i < 400; ++i) {
    const std::size_t k = rng() % count;
    sample.push_back(qs[k]);
    gpuSample.push_back(res[k]);
  }
  expectAgree(gpuSample, gto::CpuParallelBackend().solve(sample, kCars, opt), 1e-9, "10^6 sample");
  for (const auto& r : res) ASSERT_NE(r.status, EdgeStatus::kNotSolved);
  EXPECT_GE(converged, count / 2);
}

}  // namespace
