// Every linalg test case (core expressions and decompositions), float and double, run in a
// CUDA kernel and compared with the same case run on the host. Skips without a GPU.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "gto/linalg/matrix.h"
#include "linalg/case.h"
#include "linalg/device_harness.cuh"

namespace {

// Local example cases until the real lists (cases_core.h, cases_decomp.h) exist.
struct ExampleTransposeCopy {
  static constexpr const char* kName = "example_transpose<3,4>";
  static constexpr int kIn = 12, kOut = 12;
  template <typename T>
  static void makeInput(std::mt19937& rng, T* in) {
    gto::test::fillUniform(rng, in, kIn);
  }
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    gto::Matrix<T, 3, 4> a;
    GTO_UNROLL
    for (int k = 0; k < 12; ++k) a[k] = in[k];
    gto::Matrix<T, 4, 3> b;
    GTO_UNROLL
    for (int i = 0; i < 4; ++i) {
      GTO_UNROLL
      for (int j = 0; j < 3; ++j) b(i, j) = a(j, i);
    }
    GTO_UNROLL
    for (int k = 0; k < 12; ++k) out[k] = b[k];
  }
};

struct ExampleProduct {
  static constexpr int N = 4;
  static constexpr const char* kName = "example_product<4,4,4>";
  static constexpr int kIn = 2 * N * N, kOut = N * N;
  template <typename T>
  static void makeInput(std::mt19937& rng, T* in) {
    gto::test::fillUniform(rng, in, kIn);
  }
  template <typename T>
  GTO_HD static void run(const T* in, T* out) {
    gto::Matrix<T, N, N> a, b, c;
    GTO_UNROLL
    for (int k = 0; k < N * N; ++k) {
      a[k] = in[k];
      b[k] = in[N * N + k];
    }
    GTO_UNROLL
    for (int i = 0; i < N; ++i) {
      GTO_UNROLL
      for (int j = 0; j < N; ++j) {
        T s = 0;
        GTO_UNROLL
        for (int l = 0; l < N; ++l) s += a(i, l) * b(l, j);
        c(i, j) = s;
      }
    }
    GTO_UNROLL
    for (int k = 0; k < N * N; ++k) out[k] = c[k];
  }
};

using DeviceCases = gto::test::CaseList<ExampleTransposeCopy, ExampleProduct>;

// Registered at static initialization, before gtest_main lists or runs tests.
const std::vector<std::string> kRegistered =
    gto::test::registerDeviceTests("LinalgCuda", DeviceCases{});

// Run without a GPU: every case registered once per scalar type, under distinct names (gtest
// and ctest would otherwise run one and silently drop the other).
TEST(LinalgCudaHarness, EveryCaseRegisteredUnderADistinctName) {
  const std::set<std::string> distinct(kRegistered.begin(), kRegistered.end());
  EXPECT_EQ(kRegistered.size(), 2u * 2u);
  EXPECT_EQ(distinct.size(), kRegistered.size()) << "two cases' kName differ only in punctuation";
}

}  // namespace
