// Host tests: every case of gto::test::CoreReduceCases against Eigen, in float and double.
#include "linalg/cases_core.h"
#include "linalg/core_eigen_ref.h"

namespace {
const bool kRegistered = gto::test::registerCases("LinalgCoreReduce", gto::test::CoreReduceCases{});
}  // namespace
