#pragma once
// A small fixed-size thread pool for data-parallel loops over environment blocks. Owned by
// the caller (no global pool). The calling thread takes part in the work.
//
// Hand-off is through atomics: between jobs the workers spin for a short while before they
// block on a condition variable, and the caller spins for the workers' completion the same
// way. A step of a few thousand environments takes about a millisecond, while putting a
// thread to sleep and waking it again costs tens of microseconds (far more on a virtual
// machine, where waking an idle vCPU is a trip through the hypervisor); spinning keeps that
// latency off every step of a stepping loop, and the bounded spin keeps an idle pool from
// burning a core.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace sim {

class ThreadPool {
 public:
  /// How long an idle thread spins for the next job (or the caller for the workers) before
  /// it blocks: a bit longer than the gap between two steps of a tight stepping loop.
  static constexpr std::chrono::microseconds kDefaultSpin{200};

  /// @param num_threads total threads including the caller; >= 1.
  /// @param spin how long idle threads spin before blocking (0: block at once).
  explicit ThreadPool(int num_threads, std::chrono::microseconds spin = kDefaultSpin);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int num_threads() const { return static_cast<int>(workers_.size()) + 1; }

  /// Runs fn(begin, end) over [0, n) split into num_threads() contiguous chunks, and waits.
  /// Chunk c (in index order) runs on thread c, the caller being thread 0. The split depends
  /// only on n and the thread count; fn must make each index's result independent of the
  /// chunk it lands in (the simulator does), which keeps runs bitwise identical whatever the
  /// thread count. Exceptions from fn are rethrown here (the caller's first, else one of the
  /// workers'). Not reentrant: one ParallelFor at a time per pool.
  void ParallelFor(int n, const std::function<void(int, int)>& fn);

 private:
  void WorkerLoop(int worker);

  std::chrono::microseconds spin_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;  // guards the sleeping paths and error_
  std::condition_variable start_cv_;
  std::condition_variable done_cv_;
  const std::function<void(int, int)>* job_ = nullptr;  // published by generation_
  int job_n_ = 0;
  std::atomic<long> generation_{0};
  std::atomic<int> pending_{0};
  std::atomic<bool> stop_{false};
  std::exception_ptr error_;
};

}  // namespace sim
