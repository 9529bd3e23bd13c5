// expect-error: ve.*needs a vector
// ve<i>() is vector access; a 3x3 matrix is not a vector.
#include "gto/linalg/matrix.h"

float f(const gto::Matrix<float, 3, 3>& m) { return m.ve<0>(); }
