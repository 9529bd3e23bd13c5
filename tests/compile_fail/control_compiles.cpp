// expect-compile
// The control: what the negative snippets misuse, used correctly, through the same headers
// and flags. If this does not compile, the include path or flags are broken and the
// negative results mean nothing.
#include "gto/linalg.h"

float f(const gto::Matrix<float, 2, 3>& a, const gto::Matrix<float, 2, 3>& b,
        const gto::Matrix<float, 3, 2>& c, const gto::Matrix<float, 3, 3>& m,
        const gto::Vector<float, 3>& u, const gto::Vector<float, 3>& v) {
  const gto::Matrix<float, 2, 3> s = a + b;           // same shape
  const gto::Matrix<float, 2, 2> p = a * c;           // 2x3 times 3x2
  const gto::Vector<float, 3> w = gto::cross(u, v);   // 3-vectors
  const gto::Matrix<float, 2, 2> k = m.block<1, 1, 2, 2>();  // inside the 3x3
  return s.me<1, 2>() + p.me<1, 1>() + w.ve<2>() + k.me<1, 1>() + m.me<2, 0>() + v.ve<2>();
}
