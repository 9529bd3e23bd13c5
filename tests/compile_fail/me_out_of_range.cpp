// expect-error: me.*index out of range
// me<3, 0>() on a 3x3 matrix: row 3 does not exist.
#include "gto/linalg/matrix.h"

float f(const gto::Matrix<float, 3, 3>& m) { return m.me<3, 0>(); }
