/// @file
/// Ordered product of many 3x3 float matrices on the GPU: the seed's reduction benchmark.
/// Plain C++ (no CUDA headers): demos include it; the kernels live in cuda/matreduce.cu.
/// Every function here throws gto::CudaError (a std::runtime_error) when a CUDA call fails.
#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace gto {

/// The GPU reduction kernels. The product is ordered: result = M[0] * M[1] * ... * M[n-1].
/// Tree kernels 0-3 follow the CUDA SDK's reduction steps, one block per 256 matrices and one
/// launch per level of blocks; "dynamic" ones index float arrays at run time, "static" ones use
/// gto::Matrix (compile-time indices, operator*). OnePass and EigenOnePass run one launch.
enum class MatReduceKernel {
  kDynamic0,     ///< interleaved addressing, divergent branch (tid % 2s)
  kDynamic1,     ///< interleaved addressing, contiguous active threads (strided index)
  kDynamic2,     ///< sequential addressing: bank-conflict free, bit-reversed placement
  kDynamic3,     ///< as 2, last warp by shuffles instead of barriers
  kStatic0,      ///< kernel 0 with gto::Matrix
  kStatic1,      ///< kernel 1 with gto::Matrix
  kStatic2,      ///< kernel 2 with gto::Matrix
  kStatic3,      ///< kernel 3 with gto::Matrix
  kOnePass,      ///< one launch: cp.async tiles, per-thread chains, shuffles, last block combines
  kEigenOnePass  ///< kOnePass with Eigen::Matrix3f in device code
};

/// Every MatReduceKernel, in declaration order.
std::vector<MatReduceKernel> allMatReduceKernels();
/// Short command-line name of a kernel ("dynamic0" .. "static3", "onepass", "eigen").
std::string matReduceKernelName(MatReduceKernel kernel);

/// Per-thread resources of a kernel as compiled (cudaFuncGetAttributes), the seed's Tables 3-4.
struct MatReduceResources {
  int registers = 0;             ///< 32-bit registers per thread
  std::size_t localBytes = 0;    ///< local memory (stack frame and spills) per thread, bytes
  std::size_t sharedBytes = 0;   ///< static shared memory per block, bytes
  int threadsPerBlock = 0;       ///< threads per block the benchmark launches
};
/// Resources of one kernel; for the tree kernels those of the kernel every level launches.
MatReduceResources matReduceResources(MatReduceKernel kernel);

/// The current CUDA device, as the benchmark reports it.
struct MatReduceDeviceInfo {
  std::string name;           ///< e.g. "NVIDIA H100 80GB HBM3"
  int ccMajor = 0;            ///< compute capability, major
  int ccMinor = 0;            ///< compute capability, minor
  int smCount = 0;            ///< streaming multiprocessors
  std::size_t l2Bytes = 0;    ///< L2 cache size, bytes
  int driverVersion = 0;      ///< CUDA driver API version (e.g. 13000)
  int runtimeVersion = 0;     ///< CUDA runtime version linked in
};
/// Number of CUDA devices visible (0 without a GPU or driver; never throws for that).
int matReduceDeviceCount();
/// Describes device 0 (the one the benchmark uses).
MatReduceDeviceInfo matReduceDeviceInfo();

/// Device time of back-to-back calls, transfers excluded.
struct MatReduceTiming {
  double meanUs = 0;    ///< (time of `calls` back-to-back calls between two events) / calls, µs
  double medianUs = 0;  ///< median of per-call times from events recorded between calls, µs
  int calls = 0;        ///< calls in each of the two timed loops
};

/// n row-major 3x3 float matrices resident on the device, with the buffers every kernel needs.
/// Not copyable; one stream; all timing excludes host<->device transfers.
class MatReduceDevice {
 public:
  /// Copies n matrices (9*n floats, row-major each) to the device. Throws std::invalid_argument
  /// for n == 0.
  MatReduceDevice(const float* matrices, std::size_t n);
  ~MatReduceDevice();
  MatReduceDevice(const MatReduceDevice&) = delete;
  MatReduceDevice& operator=(const MatReduceDevice&) = delete;

  /// Number of matrices.
  std::size_t size() const;
  /// Runs the kernel once on a poisoned (NaN) output and returns the product, row-major.
  std::array<float, 9> reduce(MatReduceKernel kernel);
  /// Times the kernel: `warmup` untimed calls, then two loops of `calls` back-to-back calls.
  MatReduceTiming time(MatReduceKernel kernel, int warmup, int calls);
  /// Times an empty kernel launch (1 block of 1 thread), the launch-cost reference.
  MatReduceTiming timeEmptyKernel(int warmup, int calls);
  /// Times a device-to-device copy of the input's bytes, the bandwidth reference.
  MatReduceTiming timeCopy(int warmup, int calls);
  /// Blocks the one-pass kernel launches for this size (the grid of partial products).
  int onePassBlocks() const;
  /// Whether the one-pass grid is launched as one cluster (combined in shared memory).
  bool onePassClustered() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gto
