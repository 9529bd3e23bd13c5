// Kernel of the block-reduction test: one block runs CudaBlockExec::reduce, every thread
// writes what it got back.
#include <cuda_runtime.h>

#include "colloc/block_exec_device.h"
#include "cuda/block_exec_cuda.cuh"

namespace gto::test {

namespace {

__global__ void reduceKernel(const double* items, int count, double* out) {
  extern __shared__ double partial[];
  const CudaBlockExec ex;
  const Vector<double, 2> r = ex.reduce(
      count, Vector<double, 2>::zero(), partial,
      [&](int k) {
        Vector<double, 2> v;
        v[0] = items[k];
        v[1] = double(k);
        return v;
      },
      OrderFold{});
  out[2 * threadIdx.x] = r[0];
  out[2 * threadIdx.x + 1] = r[1];
}

}  // namespace

std::vector<double> deviceReduce(const std::vector<double>& items, int threads, std::string* err) {
  const int count = int(items.size());
  double *dItems = nullptr, *dOut = nullptr;
  std::vector<double> out(2 * std::size_t(threads));
  auto fail = [&](cudaError_t e) {
    *err = cudaGetErrorString(e);
    cudaFree(dItems);
    cudaFree(dOut);
    return std::vector<double>();
  };
  cudaError_t e = cudaMalloc(&dItems, items.size() * sizeof(double));
  if (e != cudaSuccess) return fail(e);
  if ((e = cudaMalloc(&dOut, out.size() * sizeof(double))) != cudaSuccess) return fail(e);
  if ((e = cudaMemcpy(dItems, items.data(), items.size() * sizeof(double), cudaMemcpyHostToDevice)) != cudaSuccess)
    return fail(e);
  reduceKernel<<<1, threads, std::size_t(threads) * 2 * sizeof(double)>>>(dItems, count, dOut);
  if ((e = cudaGetLastError()) != cudaSuccess) return fail(e);
  if ((e = cudaMemcpy(out.data(), dOut, out.size() * sizeof(double), cudaMemcpyDeviceToHost)) != cudaSuccess)
    return fail(e);
  cudaFree(dItems);
  cudaFree(dOut);
  return out;
}

}  // namespace gto::test
