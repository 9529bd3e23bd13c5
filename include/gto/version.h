/// @file
/// Library version, as built.
#pragma once

namespace gto {

/// Version string of the gputrajopt library this program links against ("major.minor.patch").
const char* version();

/// True if the library was built with its CUDA parts (the GPU backend and kernels).
bool builtWithCuda();

}  // namespace gto
