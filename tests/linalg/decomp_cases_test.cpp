// DecompCases on the host: the inputs makeInput draws are ones the cases succeed on (every
// output finite, every factorization reports ok, residuals small), so a host/device
// comparison of them compares meaningful numbers. Eigen-checked accuracy is in
// decomp_{lu,cholesky,rotation}_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "linalg/cases_decomp.h"

namespace {

constexpr int kInstances = 16;  // as many as the CUDA harness runs

/// Runs kInstances of Case for T; returns inputs and outputs, checks every output finite.
template <typename Case, typename T>
void runOnHost(std::vector<T>& in, std::vector<T>& out) {
  std::mt19937 rng(gto::test::kSeed);
  in.assign(kInstances * Case::kIn, T(0));
  out.assign(kInstances * Case::kOut, T(0));
  for (int k = 0; k < kInstances; ++k) Case::template makeInput<T>(rng, in.data() + k * Case::kIn);
  for (int k = 0; k < kInstances; ++k)
    Case::template run<T>(in.data() + k * Case::kIn, out.data() + k * Case::kOut);
  for (std::size_t o = 0; o < out.size(); ++o)
    ASSERT_TRUE(std::isfinite(out[o])) << Case::kName << ": output " << o % Case::kOut
                                       << " of instance " << o / Case::kOut;
}

/// Factorization cases write x = A^-1 b first or after N*N values of L, and ok last.
template <typename Case>
struct SolveLayout {
  static constexpr int kX = -1;  // not a factorization case
  static constexpr int kN = 0;
};
template <int N>
struct SolveLayout<gto::test::decomp::LuCase<N>> {
  static constexpr int kX = 0;
  static constexpr int kN = N;
};
template <int N>
struct SolveLayout<gto::test::decomp::LltCase<N>> {
  static constexpr int kX = N * N;
  static constexpr int kN = N;
};
template <int N, bool kQuasiDefinite>
struct SolveLayout<gto::test::decomp::LdltCaseOf<N, kQuasiDefinite>> {
  static constexpr int kX = N * N + N;
  static constexpr int kN = N;
};

template <typename Case, typename T>
void checkCase() {
  SCOPED_TRACE(::testing::Message() << Case::kName << (std::is_same_v<T, float> ? " float" : " double"));
  std::vector<T> in, out;
  runOnHost<Case, T>(in, out);
  using L = SolveLayout<Case>;
  if constexpr (L::kX >= 0) {
    constexpr int n = L::kN;
    const double tol = std::is_same_v<T, float> ? 1e-4 : 1e-12;
    for (int k = 0; k < kInstances; ++k) {
      const T* a = in.data() + k * Case::kIn;
      const T* x = out.data() + k * Case::kOut + L::kX;
      EXPECT_EQ(out[(k + 1) * Case::kOut - 1], T(1)) << "instance " << k << " not ok";
      for (int i = 0; i < n; ++i) {
        double r = -static_cast<double>(a[n * n + i]), scale = std::abs(r);
        for (int j = 0; j < n; ++j) {
          r += static_cast<double>(a[i * n + j]) * x[j];
          scale += std::abs(static_cast<double>(a[i * n + j]) * x[j]);
        }
        EXPECT_LE(std::abs(r), tol * scale) << "residual row " << i << " of instance " << k;
      }
    }
  }
}

template <typename... Cases>
void checkAll(gto::test::CaseList<Cases...>) {
  (checkCase<Cases, float>(), ...);
  (checkCase<Cases, double>(), ...);
}

TEST(LuCholeskyRotationCases, RunOnHostWithOkStatusAndSmallResiduals) {
  checkAll(gto::test::DecompCases{});
}

template <typename... Cs>
std::vector<std::string> caseNames(gto::test::CaseList<Cs...>) {
  return {Cs::kName...};
}

TEST(LuCholeskyRotationCases, NamesAreDistinct) {
  const std::vector<std::string> names = caseNames(gto::test::DecompCases{});
  for (std::size_t i = 0; i < names.size(); ++i)
    for (std::size_t j = i + 1; j < names.size(); ++j) EXPECT_NE(names[i], names[j]);
}

}  // namespace
