// Seeded random Dubins pairs and the analytic reference length, shared by the solver tests.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "gto/colloc/edge.h"
#include "gto/models/dubins_path.h"

namespace gto::test {

/// Seeded random pairs: separation 0.5..20 rho, uniform headings, random offsets.
inline std::vector<EdgeQuery> randomPairs(int count, unsigned seed, double rho) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<EdgeQuery> qs(count);
  for (auto& q : qs) {
    const double r = rho * (0.5 + 19.5 * U(rng)), a = 2 * M_PI * U(rng);
    q.start = {50 * U(rng) - 25, 50 * U(rng) - 25, 2 * M_PI * U(rng) - M_PI};
    q.goal = {q.start[0] + r * std::cos(a), q.start[1] + r * std::sin(a), 2 * M_PI * U(rng) - M_PI};
  }
  return qs;
}

/// Our analytic Dubins length of a query at turning radius rho.
inline double dubinsLength(const EdgeQuery& q, double rho) {
  using V3 = Vector<double, 3>;
  return dubinsShortestPath(V3(q.start[0], q.start[1], q.start[2]), V3(q.goal[0], q.goal[1], q.goal[2]), rho).length();
}

}  // namespace gto::test
