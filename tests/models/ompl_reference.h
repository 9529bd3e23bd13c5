// OMPL's DubinsStateSpace as an independent reference, run where its assertions cannot take
// the test binary down (Debian's OMPL 1.5.2 aborts on ordinary pairs; see OMPL-NOTES.md).
#pragma once

#include <array>
#include <optional>
#include <vector>

namespace gto::test {

/// One start/goal pose pair: {x, y, yaw} each.
struct PosePair {
  std::array<double, 3> a;  ///< start (x, y, yaw)
  std::array<double, 3> b;  ///< goal (x, y, yaw)
};

/// OMPL's Dubins distance for each pair at turning radius rho, computed in child processes;
/// a pair on which OMPL aborts yields nullopt instead of killing the caller.
std::vector<std::optional<double>> omplDubinsDistances(const std::vector<PosePair>& pairs,
                                                       double rho);

}  // namespace gto::test
