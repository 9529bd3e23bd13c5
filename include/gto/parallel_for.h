/// @file
/// parallelFor: the one fork-join loop of the host code (the CUDA backend's packing and
/// unpacking, the planners' neighbour searches).
#pragma once

#include <algorithm>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace gto {

/// f(i) for i in [begin, end) on up to hardware_concurrency() threads in contiguous ranges,
/// the calling thread among them, at least minPerThread items a thread (starting a thread
/// costs tens of microseconds: small ranges stay on the calling thread). f must be safe to
/// run concurrently for different i. The first exception thrown (by range) is rethrown once
/// every thread has finished.
template <typename F>
void parallelFor(std::size_t begin, std::size_t end, std::size_t minPerThread, const F& f) {
  const std::size_t count = end > begin ? end - begin : 0;
  const std::size_t hw = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t workers = std::min(hw, count / std::max<std::size_t>(minPerThread, 1));
  if (workers <= 1) {
    for (std::size_t i = begin; i < end; ++i) f(i);
    return;
  }
  std::vector<std::exception_ptr> errors(workers);
  const auto run = [&](std::size_t w) {
    try {
      for (std::size_t i = begin + w * count / workers; i < begin + (w + 1) * count / workers; ++i) f(i);
    } catch (...) {
      errors[w] = std::current_exception();
    }
  };
  std::vector<std::thread> threads;
  threads.reserve(workers - 1);
  for (std::size_t w = 1; w < workers; ++w) threads.emplace_back(run, w);
  run(0);
  for (std::thread& t : threads) t.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace gto
