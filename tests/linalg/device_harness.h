// Device comparison harness for the linalg test cases (see case.h), host side: each case runs
// on the host and, one thread per instance, in a CUDA kernel (device_harness.cuh); the results
// must agree. This part is plain C++ (g++), so the cases' host code is compiled once, by g++. After Eigen's
// test/gpu_common.h (run_and_compare_to_gpu): the computation is written once, in the case.
//
// Tolerance. Host and device compile the same source but do not round the same way: nvcc
// contracts a*b+c into one FMA (one rounding instead of two) wherever it likes, the host
// build (-ffp-contract=off) never does (the products, dots and factorizations fuse on both
// sides alike: gto::fmadd), and device sqrt/sin/cos/atan2 may differ
// from glibc's by an ulp or two. In a length-n sum every contraction moves the result by up
// to one rounding of a partial sum, so two correct results differ by about n ulps of the
// largest partial sum, times the conditioning of what follows (solves, inverses, chains of
// products). We compare |host - device| <= tol * max(1, |host|):
//   float:  1e-5  (~84 ulps at 1): covers n = 12 sums and well-conditioned solves/inverses.
//   double: 1e-12 (~4500 ulps at 1): the same n-ulp argument gives ~1e-14 for products; the
//           headroom covers solves and inverses of sizes up to 16 with condition number ~1e3.
// max(1, |x|) keeps entries near zero (cancellation) from demanding a relative accuracy
// neither side has. A layout, indexing or aliasing bug moves results by O(1): far outside.
#pragma once

#include <cuda_runtime.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "linalg/case.h"

namespace gto::test {

/// One (case, scalar type) as compiled for the device (device_harness.cuh): its identity, to
/// be checked against the host's, and the launcher of its kernel.
struct DeviceRun {
  const char* name;        ///< Case::kName
  int in, out;             ///< Case::kIn, Case::kOut
  std::size_t scalarSize;  ///< sizeof(T)
  /// Launches the kernel on n instances (device pointers); returns cudaGetLastError().
  cudaError_t (*launch)(const void* in, void* out, int n);
};

/// The device runs of CoreCases, float for every case, then double (linalg_device_test.cu).
std::vector<DeviceRun> coreDeviceRuns();
/// The device runs of DecompCases, likewise (linalg_device_decomp_test.cu).
std::vector<DeviceRun> decompDeviceRuns();

/// Fails the current test (fatally: returns from the enclosing void function) if a CUDA
/// runtime call does not return cudaSuccess; the message names the call and the error.
#define GTO_CUDA_ASSERT(call)                                                             \
  do {                                                                                    \
    const cudaError_t gtoErr_ = (call);                                                   \
    ASSERT_EQ(gtoErr_, cudaSuccess) << #call << " failed: " << cudaGetErrorName(gtoErr_) \
                                    << ": " << cudaGetErrorString(gtoErr_);               \
  } while (0)

/// Why CUDA device tests cannot run here, or an empty string if a device is usable.
/// Asked once per process (cudaGetDeviceCount); the answer is cached.
inline const std::string& cudaUnavailableReason() {
  static const std::string reason = [] {
    int count = 0;
    const cudaError_t err = cudaGetDeviceCount(&count);
    if (err != cudaSuccess) {
      (void)cudaGetLastError();  // clear it, so later checked calls do not report it
      return std::string("no usable CUDA device: cudaGetDeviceCount failed: ") +
             cudaGetErrorName(err) + ": " + cudaGetErrorString(err);
    }
    if (count == 0) return std::string("no CUDA device present (cudaGetDeviceCount returned 0)");
    return std::string();
  }();
  return reason;
}

/// Skips the current test with the reason when no CUDA device is usable.
#define GTO_SKIP_WITHOUT_CUDA()                                                        \
  do {                                                                                 \
    if (!::gto::test::cudaUnavailableReason().empty())                                 \
      GTEST_SKIP() << ::gto::test::cudaUnavailableReason();                            \
  } while (0)

/// Relative tolerance for host/device agreement of scalar type T (see the file comment).
template <typename T>
constexpr double deviceTolerance() {
  static_assert(std::is_same_v<T, float> || std::is_same_v<T, double>, "float or double");
  return std::is_same_v<T, float> ? 1e-5 : 1e-12;
}

/// Device buffer of n elements of T, freed on scope exit (a failed free is reported).
template <typename T>
class DeviceBuffer {
 public:
  DeviceBuffer() = default;
  DeviceBuffer(const DeviceBuffer&) = delete;
  DeviceBuffer& operator=(const DeviceBuffer&) = delete;
  ~DeviceBuffer() {
    if (ptr_ != nullptr) {
      const cudaError_t err = cudaFree(ptr_);
      EXPECT_EQ(err, cudaSuccess) << "cudaFree failed: " << cudaGetErrorString(err);
    }
  }
  /// Address of the pointer, for cudaMalloc.
  void** slot() { return reinterpret_cast<void**>(&ptr_); }
  /// Device pointer (null until allocated).
  T* get() const { return ptr_; }

 private:
  T* ptr_ = nullptr;
};

/// Number of random instances of each case run per test (one thread each).
constexpr int kDeviceInstances = 16;

/// Runs Case on host and device for T and checks agreement; fatal failures return early.
/// Inputs: one std::mt19937 seeded with kSeed, drawn instance after instance, so instance 0
/// sees the same input as the host test's first draw.
template <typename Case, typename T>
void compareHostAndDevice(const DeviceRun& device) {
  constexpr int kIn = Case::kIn;
  constexpr int kOut = Case::kOut;
  static_assert(kIn >= 0 && kOut > 0, "a case must write at least one output");
  constexpr int n = kDeviceInstances;
  ASSERT_TRUE(std::strcmp(device.name, Case::kName) == 0 && device.in == kIn && device.out == kOut &&
              device.scalarSize == sizeof(T))
      << "host and device case lists disagree: host " << Case::kName << ", device " << device.name;

  std::mt19937 rng(kSeed);
  std::vector<T> in(static_cast<std::size_t>(n) * std::max(kIn, 1), T(0));
  for (int k = 0; k < n; ++k) Case::template makeInput<T>(rng, in.data() + k * kIn);

  // NaN-prefilled outputs: an output the case forgets to write shows up as NaN.
  std::vector<T> hostOut(static_cast<std::size_t>(n) * kOut, std::numeric_limits<T>::quiet_NaN());
  for (int k = 0; k < n; ++k) Case::template run<T>(in.data() + k * kIn, hostOut.data() + k * kOut);

  DeviceBuffer<T> dIn, dOut;
  const std::size_t inBytes = in.size() * sizeof(T), outBytes = hostOut.size() * sizeof(T);
  GTO_CUDA_ASSERT(cudaMalloc(dIn.slot(), inBytes));
  GTO_CUDA_ASSERT(cudaMalloc(dOut.slot(), outBytes));
  GTO_CUDA_ASSERT(cudaMemcpy(dIn.get(), in.data(), inBytes, cudaMemcpyHostToDevice));
  GTO_CUDA_ASSERT(cudaMemset(dOut.get(), 0xFF, outBytes));  // all-ones bits: NaN in float and double
  GTO_CUDA_ASSERT(device.launch(dIn.get(), dOut.get(), n));
  GTO_CUDA_ASSERT(cudaDeviceSynchronize());
  std::vector<T> devOut(hostOut.size());
  GTO_CUDA_ASSERT(cudaMemcpy(devOut.data(), dOut.get(), outBytes, cudaMemcpyDeviceToHost));

  const double tol = deviceTolerance<T>();
  int bad = 0;
  double worst = 0.0;
  std::ostringstream report;
  for (int k = 0; k < n; ++k) {
    for (int o = 0; o < kOut; ++o) {
      const double h = hostOut[k * kOut + o], d = devOut[k * kOut + o];
      double err;
      if (!std::isfinite(h))
        err = HUGE_VAL;  // cases write every output and never produce inf/NaN from their inputs
      else
        err = std::abs(h - d) / std::max(1.0, std::abs(h));  // NaN when d is NaN
      if (!(err <= tol)) {
        if (++bad <= 8)
          report << "\n  instance " << k << ", output " << o << ": host " << h << ", device " << d
                 << (std::isfinite(h) ? "" : " (host result not finite: unwritten output?)");
        worst = std::isnan(err) ? HUGE_VAL : std::max(worst, err);
      }
    }
  }
  EXPECT_EQ(bad, 0) << Case::kName << " (" << (std::is_same_v<T, float> ? "float" : "double")
                    << "): " << bad << " of " << n * kOut << " outputs differ by more than " << tol
                    << " relative to max(1, |host|); worst " << worst << ";" << report.str()
                    << (bad > 8 ? "\n  ..." : "");
}

/// Number of cases in a CaseList.
template <typename... Cs>
constexpr std::size_t caseCount(CaseList<Cs...>) {
  return sizeof...(Cs);
}

/// The test name of (Case, T): kName with every character other than [A-Za-z0-9] turned into
/// '_' (so names work in --gtest_filter and ctest -R), then "_float" or "_double".
template <typename Case, typename T>
std::string deviceTestName() {
  std::string name = Case::kName;
  for (char& c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9'))) c = '_';
  while (!name.empty() && name.back() == '_') name.pop_back();
  return name + (std::is_same_v<T, float> ? "_float" : "_double");
}

/// One registered test: Case run on host and device for T (skips without a GPU).
template <typename Case, typename T>
class DeviceCaseTest : public ::testing::Test {
 public:
  explicit DeviceCaseTest(DeviceRun device) : device_(device) {}
  void TestBody() override {
    GTO_SKIP_WITHOUT_CUDA();
    compareHostAndDevice<Case, T>(device_);
  }

 private:
  DeviceRun device_;
};

/// Registers suite.<name>_float and suite.<name>_double for every case of a CaseList, paired
/// in order with the device runs of the same list, and returns the names registered (empty,
/// with a failing test, if the two lists differ in length). By a fold over the list
/// (::testing::RegisterTest) rather than gtest's typed tests: those recurse once per type, and
/// compilers stop at a few hundred, fewer than our cases x scalar types.
template <typename... Cs>
std::vector<std::string> registerDeviceTests(const char* suite, CaseList<Cs...>,
                                             const std::vector<DeviceRun>& device) {
  std::vector<std::string> names;
  if (device.size() != 2 * sizeof...(Cs)) return names;
  std::size_t k = 0;
  auto one = [&](auto* caseTag, auto* scalarTag) {
    using C = std::remove_pointer_t<decltype(caseTag)>;
    using T = std::remove_pointer_t<decltype(scalarTag)>;
    names.push_back(deviceTestName<C, T>());
    const DeviceRun run = device[k++];
    ::testing::RegisterTest(suite, names.back().c_str(), nullptr, C::kName, __FILE__, __LINE__,
                            [run]() -> ::testing::Test* { return new DeviceCaseTest<C, T>(run); });
  };
  (one(static_cast<Cs*>(nullptr), static_cast<float*>(nullptr)), ...);
  (one(static_cast<Cs*>(nullptr), static_cast<double*>(nullptr)), ...);
  return names;
}

}  // namespace gto::test
