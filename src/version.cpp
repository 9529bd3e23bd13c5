#include "gto/version.h"

namespace gto {

const char* version() { return GTO_VERSION_STRING; }

bool builtWithCuda() {
#if GTO_WITH_CUDA
  return true;
#else
  return false;
#endif
}

}  // namespace gto
