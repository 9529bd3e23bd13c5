// Device side of the linalg device tests: the kernels of every core case (decompositions once
// cases_decomp.h lands), float and double; the host side is linalg_device_compare.cpp.
#include "linalg/cases_core.h"
#include "linalg/device_harness.cuh"

namespace gto::test {

std::vector<DeviceRun> coreDeviceRuns() { return deviceRuns(CoreCases{}); }

}  // namespace gto::test
