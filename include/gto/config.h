/// @file
/// Execution-space and unrolling macros shared by host and device code.
#pragma once

#if defined(__CUDACC__)
/// Marks a function callable from host and device code (nvcc); empty under a host compiler.
#define GTO_HD __host__ __device__
/// Forces inlining on both host and device: small-matrix code must collapse into registers.
#define GTO_HD_INLINE __host__ __device__ __forceinline__
#else
#define GTO_HD
#define GTO_HD_INLINE inline __attribute__((always_inline))
#endif

#define GTO_PRAGMA_(x) _Pragma(#x)
#if defined(__CUDA_ARCH__)
/// Full unroll of a loop with a compile-time trip count, so array indices become constants.
#define GTO_UNROLL GTO_PRAGMA_(unroll)
#elif defined(__CUDACC__)
// nvcc's host pass: it rejects '#pragma GCC unroll' (#1675) and g++ then warns on '#pragma
// unroll'; host code in .cu files is test scaffolding, so no hint is given there.
#define GTO_UNROLL
#elif defined(__clang__)
#define GTO_UNROLL GTO_PRAGMA_(clang loop unroll(full))
#elif defined(__GNUC__)
#define GTO_UNROLL GTO_PRAGMA_(GCC unroll 64)
#else
#define GTO_UNROLL
#endif
