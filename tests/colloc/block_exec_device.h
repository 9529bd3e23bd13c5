// The CUDA side of the block-reduction test (block_exec_device.cu): CudaBlockExec::reduce
// over given items, to be compared with CpuBlockExec::reduce bit for bit.
#pragma once

#include <string>
#include <vector>

#include "gto/config.h"

namespace gto::test {

/// The tree-sensitive fold the test uses: a = 2 a + 3 b (exact for its small integers) and
/// the largest index; every order of combining gives a different first component.
struct OrderFold {
  /// The comb of CpuBlockExec::reduce / CudaBlockExec::reduce.
  template <typename V>
  GTO_HD void operator()(V& a, const V& b) const {
    a[0] = 2 * a[0] + 3 * b[0];
    a[1] = a[1] > b[1] ? a[1] : b[1];
  }
};

/// Runs one block of `threads` threads reducing items[0 .. count) with OrderFold; returns each
/// thread's result (2 values a thread), or an empty vector and the CUDA error in err.
std::vector<double> deviceReduce(const std::vector<double>& items, int threads, std::string* err);

}  // namespace gto::test
