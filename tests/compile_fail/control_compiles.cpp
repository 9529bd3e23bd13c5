// expect-compile
// The control: the operations the negative snippets misuse, used correctly. If this does not
// compile, the include path or flags are broken and the negative results mean nothing.
#include "gto/linalg/matrix.h"

float f(const gto::Matrix<float, 3, 3>& m, const gto::Vector<float, 3>& v) {
  return m.me<2, 0>() + v.ve<2>();
}
