// An outside program that uses the installed headers and library.
#include <cstdio>
#include <cstring>

#include "gto/linalg/matrix.h"
#include "gto/version.h"

int main() {
  gto::Matrix<double, 3, 3> a = gto::Matrix<double, 3, 3>::identity();
  a.me<0, 2>() = 2.0;
  const double trace = a(0, 0) + a(1, 1) + a(2, 2);
  std::printf("gputrajopt %s, cuda %d, trace %g\n", gto::version(), gto::builtWithCuda(), trace);
  return (trace == 3.0 && a(0, 2) == 2.0 && std::strlen(gto::version()) > 0) ? 0 : 1;
}
