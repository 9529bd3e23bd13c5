/// @file
/// Backends by name for the command-line tools: serial, parallel, ipopt (when built), cuda
/// (when built). Unknown or unavailable names throw std::invalid_argument with the list.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "gto/colloc/backend.h"
#ifdef GTO_HAVE_IPOPT
#include "gto/colloc/ipopt_backend.h"
#endif
#ifdef GTO_HAVE_CUDA_BACKEND
#include "cuda/cuda_backend.h"
#endif

namespace gto::demo {

/// Names this build accepts, comma separated.
inline std::string availableBackends() {
  std::string s = "serial, parallel";
#ifdef GTO_HAVE_IPOPT
  s += ", ipopt";
#endif
#ifdef GTO_HAVE_CUDA_BACKEND
  s += ", cuda";
#endif
  return s;
}

/// The backend called name; threads applies to "parallel" (0: all cores). "cuda" without
/// a usable GPU throws gto::CudaUnavailable (a std::runtime_error) saying why.
inline std::unique_ptr<SteerBackend> makeBackend(const std::string& name, unsigned threads = 0) {
  if (name == "serial") return std::make_unique<CpuSerialBackend>();
  if (name == "parallel") return std::make_unique<CpuParallelBackend>(threads);
#ifdef GTO_HAVE_IPOPT
  if (name == "ipopt") return std::make_unique<IpoptBackend>();
#endif
#ifdef GTO_HAVE_CUDA_BACKEND
  if (name == "cuda") return std::make_unique<CudaBackend>();
#endif
  if (name == "cuda" || name == "ipopt")
    throw std::invalid_argument("backend '" + name + "' is not available in this build (available: " +
                                availableBackends() + ")");
  throw std::invalid_argument("unknown backend '" + name + "' (available: " + availableBackends() + ")");
}

}  // namespace gto::demo
