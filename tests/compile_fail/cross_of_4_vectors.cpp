// expect-error: vector operands have the wrong number of entries
// The cross product is defined for 3-vectors only.
#include "gto/linalg.h"

gto::Vector<double, 4> f(const gto::Vector<double, 4>& a, const gto::Vector<double, 4>& b) {
  return gto::cross(a, b);
}
