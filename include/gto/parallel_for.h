/// @file
/// parallelFor: the one fork-join loop of the host code (the CUDA backend's packing and
/// unpacking, the planners' neighbour searches), on a pool of threads that outlives the
/// calls: a planner round or a GPU batch of a few hundred edges is over in a millisecond,
/// and starting and joining 15 threads each time took a good part of that. Waking a thread
/// that sleeps costs some tens of microseconds too, so the threads spin a while after each
/// job before they sleep (OpenMP's wait policy): the CUDA backend's packing and unpacking
/// are two fork-joins per chunk, a fraction of a millisecond apart.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace gto {

namespace detail {

/// A spin-wait step: tells the core that this is a wait loop (x86: pause, through the
/// compiler's builtin rather than <immintrin.h> in every includer).
inline void spinPause() {
#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
  __builtin_ia32_pause();
#else
  std::this_thread::yield();
#endif
}

/// Spins until done() or for at most `limit`, yielding the core every few hundred steps (a
/// machine with more busy threads than cores still runs the thread being waited for).
/// Returns done().
template <typename Done>
bool spinUntil(const Done& done, std::chrono::microseconds limit) {
  if (limit.count() <= 0) return done();
  const auto until = std::chrono::steady_clock::now() + limit;
  for (unsigned i = 1;; ++i) {
    if (done()) return true;
    spinPause();
    if (i % 256 == 0) {
      if (std::chrono::steady_clock::now() >= until) return done();
      std::this_thread::yield();
    }
  }
}

/// How long the pool's threads, and a caller waiting for them, spin before they sleep:
/// GTO_POOL_SPIN_US microseconds if set (0: sleep at once), else 1 ms.
inline std::chrono::microseconds poolSpinTime() {
  const char* env = std::getenv("GTO_POOL_SPIN_US");
  if (env == nullptr || *env == '\0') return std::chrono::microseconds(1000);
  char* end = nullptr;
  const long v = std::strtol(env, &end, 10);
  return std::chrono::microseconds(end != env && v > 0 ? v : 0);
}

/// hardware_concurrency() - 1 threads, started on first use, that run one fork-join job at a
/// time; the calling thread takes part as worker 0.
class ForkJoinPool {
 public:
  /// The process's pool (function-local static: one for every translation unit).
  static ForkJoinPool& instance() {
    static ForkJoinPool pool;
    return pool;
  }

  /// Threads of the pool besides the caller.
  std::size_t threads() const { return threads_.size(); }

  /// Runs job(w) for every w in [0, workers): w = 0 on the caller, the others on the pool,
  /// and returns when all are done. False, having run nothing, if workers - 1 exceeds the
  /// pool or the pool is busy (another thread's job, or a job calling parallelFor from
  /// inside): the caller then starts threads of its own. job must not throw. The caller
  /// spins for the pool's threads to finish before it sleeps, as they spin for work.
  bool run(std::size_t workers, const std::function<void(std::size_t)>& job) {
    if (workers - 1 > threads_.size()) return false;
    std::unique_lock<std::mutex> turn(busy_, std::try_to_lock);
    if (!turn.owns_lock()) return false;
    {
      std::lock_guard<std::mutex> lock(m_);
      job_ = &job;
      workers_ = workers;
      next_ = 1;
      finished_ = 1;  // worker 0, counted when the caller is done below
      ++generation_;
    }
    wake_.notify_all();  // a system call only where a thread sleeps
    job(0);
    std::unique_lock<std::mutex> lock(m_);
    // Unclaimed workers are run here rather than waited for (a pool thread may be slow to
    // wake).
    while (next_ < workers_) {
      const std::size_t w = next_++;
      lock.unlock();
      job(w);
      lock.lock();
      ++finished_;
    }
    if (finished_ != workers_) {
      lock.unlock();
      spinUntil([&] { return finished_.load(std::memory_order_acquire) == workers; }, spin_);
      lock.lock();
    }
    done_.wait(lock, [&] { return finished_ == workers_; });
    job_ = nullptr;
    return true;
  }

  ForkJoinPool(const ForkJoinPool&) = delete;
  ForkJoinPool& operator=(const ForkJoinPool&) = delete;

  ~ForkJoinPool() {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : threads_) t.join();
  }

 private:
  ForkJoinPool() : spin_(poolSpinTime()) {
    const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
    threads_.reserve(hw - 1);
    for (unsigned i = 1; i < hw; ++i) threads_.emplace_back([this] { loop(); });
  }

  void loop() {
    std::uint64_t seen = 0;
    std::unique_lock<std::mutex> lock(m_);
    for (;;) {
      if (!stop_ && generation_ == seen) {
        // Spin for the next job first; the wait below then finds it, or sleeps.
        lock.unlock();
        spinUntil([&] { return stop_.load(std::memory_order_acquire) ||
                               generation_.load(std::memory_order_acquire) != seen; },
                  spin_);
        lock.lock();
      }
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      while (job_ != nullptr && next_ < workers_) {
        const std::size_t w = next_++;
        const std::function<void(std::size_t)>* job = job_;
        lock.unlock();
        (*job)(w);
        lock.lock();
        if (++finished_ == workers_) done_.notify_one();
      }
    }
  }

  const std::chrono::microseconds spin_;  // see poolSpinTime
  std::mutex busy_;  // held by the caller of the job in flight
  std::mutex m_;     // guards everything below; the atomics are written under it too, and
                     // read without it only to spin (the waits re-check them under it)
  std::condition_variable wake_, done_;
  const std::function<void(std::size_t)>* job_ = nullptr;
  std::size_t workers_ = 0, next_ = 0;
  std::atomic<std::size_t> finished_{0};
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

}  // namespace detail

/// f(i) for i in [begin, end) on up to hardware_concurrency() threads in contiguous ranges,
/// the calling thread among them, at least minPerThread items a thread (waking a thread
/// costs microseconds: small ranges stay on the calling thread). The threads are the
/// process's ForkJoinPool; while it is busy, threads of this call's own. f must be safe to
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
  const std::function<void(std::size_t)> run = [&](std::size_t w) {
    try {
      for (std::size_t i = begin + w * count / workers; i < begin + (w + 1) * count / workers; ++i) f(i);
    } catch (...) {
      errors[w] = std::current_exception();
    }
  };
  if (!detail::ForkJoinPool::instance().run(workers, run)) {
    std::vector<std::thread> threads;
    threads.reserve(workers - 1);
    for (std::size_t w = 1; w < workers; ++w) threads.emplace_back(run, w);
    run(0);
    for (std::thread& t : threads) t.join();
  }
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace gto
