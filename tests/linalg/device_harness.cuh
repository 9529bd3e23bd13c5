// Device comparison harness for the linalg test cases, device side: one kernel per (case,
// scalar type), one thread per instance, and the table of their launchers that the host side
// (device_harness.h) pairs with the same cases run on the host. Only the cases' device code
// is compiled here.
#pragma once

#include <cuda_runtime.h>

#include <cstddef>
#include <type_traits>
#include <vector>

#include "linalg/case.h"
#include "linalg/device_harness.h"

namespace gto::test {

/// Does a case's data (kIn inputs and kOut outputs, all held as Matrix values by run()) need
/// more than the ~200 registers a thread can give data (255 minus addresses and loop state)?
/// Then spilling is register pressure by arithmetic, not a failure of compile-time indexing.
template <typename Case, typename T>
constexpr bool dataExceedsRegisters() {
  return (Case::kIn + Case::kOut) * int(sizeof(T) / 4) > 200;
}

/// Case::kMaySpill<T> if the case declares that variable template (for cases whose live
/// temporaries, not their inputs, exceed the register file, e.g. a 16x16 double factor and
/// its inverse), else dataExceedsRegisters. Such a case's kernel has another name, which the
/// register-residency check (tests/resources) lists as exempt instead of failing on; every
/// other kernel must keep everything in registers.
template <typename Case, typename T, typename = void>
struct CaseMaySpill : std::bool_constant<dataExceedsRegisters<Case, T>()> {};
template <typename Case, typename T>
struct CaseMaySpill<Case, T, std::void_t<decltype(Case::template kMaySpill<T>)>>
    : std::bool_constant<Case::template kMaySpill<T> || dataExceedsRegisters<Case, T>()> {};

/// Instance k of Case: reads in[k * kIn ..], writes out[k * kOut ..].
template <typename Case, typename T>
__device__ __forceinline__ void runCaseInstance(const T* __restrict__ in, T* __restrict__ out,
                                                int instances) {
  const int k = blockIdx.x * blockDim.x + threadIdx.x;
  if (k < instances)
    Case::template run<T>(in + static_cast<std::size_t>(k) * Case::kIn,
                          out + static_cast<std::size_t>(k) * Case::kOut);
}

/// One kernel per (case, scalar type), one thread per instance; must keep everything in
/// registers (checked by tests/resources).
template <typename Case, typename T>
__global__ void runCaseKernel(const T* __restrict__ in, T* __restrict__ out, int instances) {
  runCaseInstance<Case, T>(in, out, instances);
}

/// The same for cases that declare kMaySpill: exempt from the residency check, by name.
template <typename Case, typename T>
__global__ void runMaySpillCaseKernel(const T* __restrict__ in, T* __restrict__ out, int instances) {
  runCaseInstance<Case, T>(in, out, instances);
}

/// Launches (Case, T)'s kernel on n instances; in and out are device pointers.
template <typename Case, typename T>
cudaError_t launchCase(const void* in, void* out, int n) {
  constexpr int kBlock = 64;
  const int blocks = (n + kBlock - 1) / kBlock;
  const T* dIn = static_cast<const T*>(in);
  T* dOut = static_cast<T*>(out);
  if constexpr (CaseMaySpill<Case, T>::value)
    runMaySpillCaseKernel<Case, T><<<blocks, kBlock>>>(dIn, dOut, n);
  else
    runCaseKernel<Case, T><<<blocks, kBlock>>>(dIn, dOut, n);
  return cudaGetLastError();
}

/// The device runs of a CaseList: float for every case, then double (the order
/// registerDeviceTests expects).
template <typename... Cs>
std::vector<DeviceRun> deviceRuns(CaseList<Cs...>) {
  return {DeviceRun{Cs::kName, Cs::kIn, Cs::kOut, sizeof(float), &launchCase<Cs, float>}...,
          DeviceRun{Cs::kName, Cs::kIn, Cs::kOut, sizeof(double), &launchCase<Cs, double>}...};
}

}  // namespace gto::test
