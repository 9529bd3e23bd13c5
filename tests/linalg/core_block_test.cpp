// Host tests: every case of gto::test::CoreBlockCases against Eigen, in float and double.
#include "linalg/cases_core.h"
#include "linalg/core_eigen_ref.h"

namespace {
const bool kRegistered = gto::test::registerCases("LinalgCoreBlock", gto::test::CoreBlockCases{});
}  // namespace
