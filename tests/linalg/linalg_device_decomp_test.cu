// Device side of the linalg device tests for the decompositions and rotations: the kernels of
// every DecompCases case, float and double; the host side is linalg_device_decomp_compare.cpp.
// Apart from linalg_device_test.cu so that the two compile in parallel.
#include "linalg/cases_decomp.h"
#include "linalg/device_harness.cuh"

namespace gto::test {

std::vector<DeviceRun> decompDeviceRuns() { return deviceRuns(DecompCases{}); }

}  // namespace gto::test
