// expect-error: operands must have the same shape
// A 2x3 plus a 3x2: same number of entries, different shapes.
#include "gto/linalg.h"

gto::Matrix<float, 2, 3> f(const gto::Matrix<float, 2, 3>& a, const gto::Matrix<float, 3, 2>& b) {
  return a + b;
}
