// expect-error: block<r0, c0, R, C> exceeds the matrix
// A 2x2 block at (2, 2) of a 3x3 matrix would need rows and columns 2..3.
#include "gto/linalg.h"

gto::Matrix<float, 2, 2> f(const gto::Matrix<float, 3, 3>& m) { return m.block<2, 2, 2, 2>(); }
