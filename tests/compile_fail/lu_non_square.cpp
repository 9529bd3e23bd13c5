// expect-error: square|operands must have the same shape
// LU is defined for square matrices only (today the 2x3 is refused on conversion to the 2x2
// that Lu<float, 2> takes; a dedicated "square" message would be clearer and also matches).
#include "gto/linalg.h"
#include "gto/linalg/lu.h"

float f(const gto::Matrix<float, 2, 3>& a) { return gto::Lu<float, 2>(a).determinant(); }
