// Every decomposition and rotation case (cases_decomp.h), float and double, run in a CUDA
// kernel (linalg_device_decomp_test.cu) and compared with the same case run on the host
// (device_harness.h); skips with the reason without a GPU.
// Names: LinalgCudaDecomp.<case>_<float|double>.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "linalg/case.h"
#include "linalg/cases_decomp.h"
#include "linalg/device_harness.h"

namespace {

const std::vector<gto::test::DeviceRun> kDecompRuns = gto::test::decompDeviceRuns();
const std::vector<std::string> kDecomp =
    gto::test::registerDeviceTests("LinalgCudaDecomp", gto::test::DecompCases{}, kDecompRuns);

TEST(LinalgCudaHarness, EveryDecompCaseRegisteredUnderADistinctName) {
  const std::size_t cases = gto::test::caseCount(gto::test::DecompCases{});
  ASSERT_EQ(kDecompRuns.size(), 2 * cases) << "linalg_device_decomp_test.cu compiles another list";
  EXPECT_EQ(kDecomp.size(), 2 * cases);
  const std::set<std::string> distinct(kDecomp.begin(), kDecomp.end());
  EXPECT_EQ(distinct.size(), kDecomp.size()) << "two cases' kName differ only in punctuation";
}

}  // namespace
