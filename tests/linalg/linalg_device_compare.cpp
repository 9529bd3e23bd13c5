// Every linalg test case (core expressions and views; decompositions once cases_decomp.h
// lands), float and double, run in a CUDA kernel (linalg_device_test.cu) and compared with the
// same case run on the host (device_harness.h). Without a GPU each such test skips with the
// reason. Names: LinalgCudaCore.<case>_<float|double>, so --gtest_filter='*Cuda*' selects them.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "linalg/case.h"
#include "linalg/cases_core.h"
#include "linalg/device_harness.h"

namespace {

// Registered at static initialization, before gtest_main lists or runs tests.
const std::vector<gto::test::DeviceRun> kCoreRuns = gto::test::coreDeviceRuns();
const std::vector<std::string> kCore =
    gto::test::registerDeviceTests("LinalgCudaCore", gto::test::CoreCases{}, kCoreRuns);

// Run without a GPU: host and device lists agree, and every case is registered once per
// scalar type under a distinct name (gtest and ctest would otherwise drop one of two).
TEST(LinalgCudaHarness, EveryCaseRegisteredUnderADistinctName) {
  const std::size_t cases = gto::test::caseCount(gto::test::CoreCases{});
  ASSERT_EQ(kCoreRuns.size(), 2 * cases) << "linalg_device_test.cu compiles another case list";
  EXPECT_EQ(kCore.size(), 2 * cases);
  const std::set<std::string> distinct(kCore.begin(), kCore.end());
  EXPECT_EQ(distinct.size(), kCore.size()) << "two cases' kName differ only in punctuation";
}

}  // namespace
