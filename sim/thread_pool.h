#pragma once
// A small fixed-size thread pool for data-parallel loops over environment blocks. Owned by
// the caller (no global pool). The calling thread takes part in the work.

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace sim {

class ThreadPool {
 public:
  /// @param num_threads total threads including the caller; >= 1.
  explicit ThreadPool(int num_threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int num_threads() const { return static_cast<int>(workers_.size()) + 1; }

  /// Runs fn(begin, end) over [0, n) split into num_threads() contiguous chunks, and waits.
  /// The split depends only on n and the thread count; fn must make each index's result
  /// independent of the chunk it lands in (the simulator does), which keeps runs bitwise
  /// identical whatever the thread count. Exceptions from fn are rethrown here.
  void ParallelFor(int n, const std::function<void(int, int)>& fn);

 private:
  void WorkerLoop(int worker);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_cv_;
  std::condition_variable done_cv_;
  const std::function<void(int, int)>* job_ = nullptr;
  int job_n_ = 0;
  long generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace sim
