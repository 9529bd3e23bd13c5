// expect-error: matrix product needs lhs columns == rhs rows
// A 2x3 times a 2x3: inner dimensions 3 and 2 differ.
#include "gto/linalg.h"

gto::Matrix<float, 2, 3> f(const gto::Matrix<float, 2, 3>& a, const gto::Matrix<float, 2, 3>& b) {
  return a * b;
}
