// Test-case convention shared by the host tests (against Eigen) and the device tests (the
// same case run in a CUDA kernel and compared with the host result), after Eigen's
// test/gpu_common.h idea: write the computation once, run it in both places.
//
// A case is a struct with
//   static constexpr const char* kName;        // e.g. "product<3,4,2>"
//   static constexpr int kIn, kOut;             // number of scalars read / written
//   template <typename T> static void makeInput(std::mt19937& rng, T* in);  // host only
//   template <typename T> GTO_HD static void run(const T* in, T* out);      // host + device
// makeInput draws seeded random inputs suited to the case (never zeros; well-conditioned
// where the operation needs it). run() must use only gto/linalg.
//
// Size sweeps: the Eigen-checked host tests run every operation at sizes 1..12 (core) and
// 1..16 (factorizations). With GTO_TEST_REDUCED_SIZES defined (the sanitizer build, where
// instrumenting every size of every fully unrolled case costs minutes a file) they run a
// subset that keeps the edge cases: size 1, small sizes and non-powers of two, and the
// maximum (cases_core.h, cases_decomp.h, decomp_test_util.h).
#pragma once

#include <random>

#include "gto/config.h"

namespace gto::test {

/// A compile-time list of case types (iterated by the host and device test drivers).
template <typename... Cases>
struct CaseList {};

/// Concatenation of case lists.
template <typename... Lists>
struct ConcatCases;
template <typename... A>
struct ConcatCases<CaseList<A...>> {
  using type = CaseList<A...>;
};
template <typename... A, typename... B, typename... Rest>
struct ConcatCases<CaseList<A...>, CaseList<B...>, Rest...> {
  using type = typename ConcatCases<CaseList<A..., B...>, Rest...>::type;
};

/// Fills n scalars with uniform values in [lo, hi] from rng (host only).
template <typename T>
inline void fillUniform(std::mt19937& rng, T* out, int n, double lo = -1.0, double hi = 1.0) {
  std::uniform_real_distribution<double> d(lo, hi);
  for (int k = 0; k < n; ++k) out[k] = static_cast<T>(d(rng));
}

/// Fixed seed used by every linalg test, so failures reproduce.
constexpr unsigned kSeed = 20261213u;

}  // namespace gto::test
