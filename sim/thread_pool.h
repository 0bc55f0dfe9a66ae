#pragma once
// A small fixed-size thread pool for data-parallel loops over environment blocks. Owned by
// the caller (no global pool). The calling thread takes part in the work.
//
// Two things keep a second thread close to doubling the throughput:
//  - Hand-off through atomics: between jobs the workers spin for a short while before they
//    block, so a tight stepping loop never pays for putting a thread to sleep and waking it
//    (tens of microseconds, far more on a virtual machine, against ~1 ms per step).
//  - Owner-first work stealing: thread t owns a contiguous range of the indices and takes it
//    piece by piece, front to back (so each thread keeps streaming through its own part of
//    the state); a thread that runs out takes pieces from the others' ranges. A thread that
//    the OS has descheduled (a loaded machine) or that was asleep holds up no more than the
//    piece it is on, and the caller does not wait for a worker that has taken nothing.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace sim {

class ThreadPool {
 public:
  /// How long an idle thread spins for the next job (or the caller for the last pieces)
  /// before it blocks: well above the gap between two steps of a tight stepping loop.
  static constexpr std::chrono::microseconds kDefaultSpin{200};

  /// fn(begin, end, thread): do indices [begin, end) on thread `thread`, in
  /// [0, num_threads()) (0 is the caller), e.g. to pick that thread's scratch memory.
  using Job = std::function<void(int begin, int end, int thread)>;

  /// @param num_threads total threads including the caller; >= 1.
  /// @param spin how long idle threads spin before blocking (0: block at once).
  explicit ThreadPool(int num_threads, std::chrono::microseconds spin = kDefaultSpin);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int num_threads() const { return static_cast<int>(workers_.size()) + 1; }

  /// Runs fn over [0, n) in pieces of `grain` indices (the last one shorter), each piece
  /// exactly once, and waits for all of them. Which thread runs which piece varies from call
  /// to call: fn must make every index's result independent of the thread (the simulator
  /// does, which keeps runs bitwise identical whatever the thread count). Sleeping workers
  /// are woken only for jobs of at least kWakePieces pieces; smaller jobs are shared with
  /// the workers that are awake. The first exception thrown by fn is rethrown here once all
  /// pieces are done (the other pieces still run). Not reentrant: one job at a time.
  void ParallelFor(int n, int grain, const Job& fn);
  static constexpr int kWakePieces = 8;

 private:
  // Claim word of one thread's range: job generation (high 32 bits), next piece (16 bits),
  // end piece (16 bits). One atomic word, so a thread still holding an old generation can
  // never claim a piece of a newer job.
  struct alignas(64) Range {
    std::atomic<std::uint64_t> word{0};
  };
  // Pieces finished by one thread in the current job, on a cache line of its own: one shared
  // counter bounced between the cores on every piece (~2 % of a step at 16 envs a piece).
  struct alignas(64) Done {
    std::atomic<int> pieces{0};
  };
  static constexpr int kMaxPieces = 0xffff;

  void WorkerLoop(int thread);
  // Claims and runs pieces of job `gen`, own range first; returns when none are left.
  void Work(int thread, std::uint32_t gen);
  void RunPiece(int piece, int thread);
  bool AllDone() const;

  std::chrono::microseconds spin_;
  std::vector<std::thread> workers_;
  std::unique_ptr<Range[]> ranges_;
  std::unique_ptr<Done[]> done_;
  // The job: written before generation_ is published, read only by a thread holding a
  // claimed, unfinished piece (the caller does not return before every piece is done).
  const Job* job_ = nullptr;
  int job_n_ = 0;
  int job_grain_ = 1;
  int job_pieces_ = 0;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<int> sleepers_{0};
  std::atomic<bool> stop_{false};
  std::mutex mutex_;  // guards the blocking paths and error_
  std::condition_variable start_cv_;
  std::condition_variable done_cv_;
  std::exception_ptr error_;
};

}  // namespace sim
