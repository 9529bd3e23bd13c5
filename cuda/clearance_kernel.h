/// @file
/// The dense clearance kernel: one block per trajectory, env/clearance_batch.h's block check.
/// Internal to cuda/ (CUDA runtime types).
#pragma once

#include <cuda_runtime_api.h>

#include "gto/env/clearance_batch.h"

namespace gto::cuda {

/// Threads per block of the clearance kernel (one warp: trajectories have ~16-64 intervals).
constexpr int kClearanceThreads = 32;

/// Launches the check of count trajectories on stream: trajectory p has the intervals
/// iv[first[p] .. first[p + 1]) (at least one); out gets kClearanceReduceWidth doubles each.
/// All pointers are device memory; forest points into device memory as well.
void launchClearanceKernel(const env::PackedInterval* iv, const int* first, int count, const env::FlatForest& forest,
                           double maxStep, double* out, cudaStream_t stream);

}  // namespace gto::cuda
