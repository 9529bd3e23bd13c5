// Host-only driver for the core linalg cases: the Eigen adapter their reference() is written
// against, and the registration of one GoogleTest per case and scalar type.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "linalg/case.h"

namespace gto::test {

/// What a case's reference() uses to read inputs into Eigen and write results back.
struct EigenRef {
  /// Eigen fixed-size matrix type of a shape.
  template <typename T, int R, int C>
  using Mat = Eigen::Matrix<T, R, C>;
  /// Loads an R x C matrix stored row-major at in.
  template <typename T, int R, int C>
  static Mat<T, R, C> load(const T* in) {
    Mat<T, R, C> m;
    for (int i = 0; i < R; ++i)
      for (int j = 0; j < C; ++j) m(i, j) = in[i * C + j];
    return m;
  }
  /// Writes an Eigen expression row-major at out; returns the position after it.
  template <typename D>
  static typename D::Scalar* put(const Eigen::MatrixBase<D>& e, typename D::Scalar* out) {
    const auto m = e.eval();
    for (int i = 0; i < m.rows(); ++i)
      for (int j = 0; j < m.cols(); ++j) *out++ = m(i, j);
    return out;
  }
  /// Writes a scalar at out; returns the position after it.
  template <typename T>
  static T* put(T s, T* out) {
    *out = s;
    return out + 1;
  }
};

/// Compares n outputs with their reference entry by entry, relative to the largest
/// reference entry (at least 1).
template <typename T>
void expectNearReference(const char* name, const T* out, const T* ref, int n) {
  double scale = 1.0;
  for (int k = 0; k < n; ++k) scale = std::max(scale, std::abs(double(ref[k])));
  const double tol = (sizeof(T) == 4 ? 2e-6 : 4e-15) * scale;
  for (int k = 0; k < n; ++k) {
    ASSERT_TRUE(std::isfinite(double(ref[k]))) << name << ": reference entry " << k;
    EXPECT_NEAR(double(out[k]), double(ref[k]), tol) << name << ": entry " << k;
  }
}

/// Runs Case for scalar T on seeded inputs and compares it with its Eigen reference.
template <typename Case, typename T>
void checkAgainstEigen() {
  std::mt19937 rng(kSeed);
  T in[Case::kIn];
  Case::template makeInput<T>(rng, in);
  T out[Case::kOut];
  T ref[Case::kOut];
  std::fill(out, out + Case::kOut, std::numeric_limits<T>::quiet_NaN());
  std::fill(ref, ref + Case::kOut, std::numeric_limits<T>::quiet_NaN());
  Case::template run<T>(in, out);
  Case::template reference<T, EigenRef>(in, ref);
  expectNearReference(Case::kName, out, ref, Case::kOut);
}

/// Test name from a case name: "product<3,4,2>" -> "product_3_4_2".
inline std::string testName(const char* caseName, const char* type) {
  std::string s;
  for (const char* p = caseName; *p; ++p) {
    if (*p == '<' || *p == ',') s += '_';
    else if (*p != '>') s += *p;
  }
  return s + "_" + type;
}

template <typename Case, typename T>
void registerCase(const char* suite, const char* type) {
  ::testing::RegisterTest(suite, testName(Case::kName, type).c_str(), nullptr, nullptr, __FILE__,
                          __LINE__, []() -> ::testing::Test* {
                            struct CaseTest : ::testing::Test {
                              void TestBody() override { checkAgainstEigen<Case, T>(); }
                            };
                            return new CaseTest;
                          });
}

/// Registers one test per case and scalar type (float, double) under suite.
template <typename... Cases>
bool registerCases(const char* suite, CaseList<Cases...>) {
  (registerCase<Cases, float>(suite, "float"), ...);
  (registerCase<Cases, double>(suite, "double"), ...);
  return true;
}

}  // namespace gto::test
