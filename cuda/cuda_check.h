/// @file
/// GTO_CUDA_CHECK: turns every failed CUDA runtime call into a gto::CudaError.
/// Only sources under cuda/ include this header (it pulls in the CUDA runtime API).
#pragma once

#include <cuda_runtime_api.h>

#include <cstdio>
#include <stdexcept>
#include <string>

namespace gto {

/// A CUDA runtime call failed; what() reads "file:line: call: error name: error string".
class CudaError : public std::runtime_error {
 public:
  /// Builds the message from the failed call's status, its source text and location.
  CudaError(cudaError_t status, const char* call, const char* file, int line)
      : std::runtime_error(std::string(file) + ":" + std::to_string(line) + ": " + call + ": " +
                           cudaGetErrorName(status) + ": " + cudaGetErrorString(status)),
        status_(status),
        call_(call),
        file_(file),
        line_(line) {}

  /// The status the call returned (never cudaSuccess).
  cudaError_t status() const noexcept { return status_; }
  /// The call as written in the source.
  const std::string& call() const noexcept { return call_; }
  /// Source file of the call.
  const std::string& file() const noexcept { return file_; }
  /// Source line of the call.
  int line() const noexcept { return line_; }

 private:
  cudaError_t status_;
  std::string call_;
  std::string file_;
  int line_;
};

namespace detail {
/// Throws CudaError unless status is cudaSuccess; the target of GTO_CUDA_CHECK.
inline void cudaCheck(cudaError_t status, const char* call, const char* file, int line) {
  if (status != cudaSuccess) throw CudaError(status, call, file, line);
}
/// Reports a failed call on stderr without throwing; for destructors and other noexcept paths.
inline void cudaCheckNoThrow(cudaError_t status, const char* call, const char* file, int line) noexcept {
  if (status != cudaSuccess)
    std::fprintf(stderr, "%s:%d: %s: %s: %s\n", file, line, call, cudaGetErrorName(status),
                 cudaGetErrorString(status));
}
}  // namespace detail

}  // namespace gto

/// Evaluates a CUDA runtime call once and throws gto::CudaError if it did not succeed.
/// After a kernel launch use GTO_CUDA_CHECK(cudaGetLastError()).
#define GTO_CUDA_CHECK(call) ::gto::detail::cudaCheck((call), #call, __FILE__, __LINE__)
/// Like GTO_CUDA_CHECK but reports on stderr instead of throwing (destructors, cleanup).
#define GTO_CUDA_CHECK_NOTHROW(call) ::gto::detail::cudaCheckNoThrow((call), #call, __FILE__, __LINE__)
