#include "sim/thread_pool.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace sim {
namespace {

inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();  // lets the sibling hyperthread run and saves power while spinning
#endif
}

// Waits until ready() or `spin` has passed, without blocking; true if ready. The first 20 us
// are a pure spin (the other threads are running and about to finish a piece, or the caller
// is about to post the next step); after that the wait yields the CPU on every round, in
// case the thread being waited for is queued behind this one on the same CPU (a machine
// with more runnable threads than cores). The clock is read every 64 polls only.
template <typename Ready>
bool SpinUntil(std::chrono::microseconds spin, Ready ready) {
  if (spin.count() <= 0) return ready();
  constexpr std::chrono::microseconds kPureSpin{20};
  const auto start = std::chrono::steady_clock::now();
  const auto yield_from = start + std::min(spin, kPureSpin), deadline = start + spin;
  for (;;) {
    for (int k = 0; k < 64; ++k) {
      if (ready()) return true;
      CpuRelax();
    }
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return ready();
    if (now >= yield_from) std::this_thread::yield();
  }
}

constexpr std::uint64_t Word(std::uint32_t gen, int next, int end) {
  return (static_cast<std::uint64_t>(gen) << 32) | (static_cast<std::uint64_t>(next) << 16) |
         static_cast<std::uint64_t>(end);
}

}  // namespace

ThreadPool::ThreadPool(int num_threads, std::chrono::microseconds spin)
    : spin_(spin),
      ranges_(std::make_unique<Range[]>(num_threads > 0 ? num_threads : 1)),
      done_(std::make_unique<Done[]>(num_threads > 0 ? num_threads : 1)) {
  if (num_threads < 1) throw std::invalid_argument("ThreadPool: num_threads must be >= 1");
  for (int t = 1; t < num_threads; ++t) workers_.emplace_back([this, t] { WorkerLoop(t); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true);
  }
  start_cv_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void ThreadPool::RunPiece(int piece, int thread) {
  const int begin = piece * job_grain_;
  const int end = std::min(job_n_, begin + job_grain_);
  try {
    (*job_)(begin, end, thread);
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!error_) error_ = std::current_exception();
  }
  // Release: the piece's writes are visible to the caller once it has seen this count.
  done_[thread].pieces.fetch_add(1, std::memory_order_release);
}

bool ThreadPool::AllDone() const {
  int sum = 0;
  for (int t = 0; t < num_threads(); ++t) sum += done_[t].pieces.load(std::memory_order_acquire);
  return sum == job_pieces_;
}

void ThreadPool::Work(int thread, std::uint32_t gen) {
  const int T = num_threads();
  for (int k = 0; k < T; ++k) {
    std::atomic<std::uint64_t>& word = ranges_[(thread + k) % T].word;
    std::uint64_t w = word.load(std::memory_order_acquire);
    for (;;) {
      if (static_cast<std::uint32_t>(w >> 32) != gen) return;  // that job is over
      const int next = static_cast<int>((w >> 16) & 0xffff), end = static_cast<int>(w & 0xffff);
      if (next >= end) break;  // this range is used up: try the next thread's
      if (word.compare_exchange_weak(w, w + (1u << 16), std::memory_order_acq_rel,
                                     std::memory_order_acquire)) {
        RunPiece(next, thread);
        w = word.load(std::memory_order_acquire);
      }
    }
  }
  // Out of pieces. The caller may have given up spinning for the last of them: wake it.
  // Locking first orders this after its predicate check, so the notification cannot be
  // lost; every thread that ran a piece passes here after counting it.
  if (thread != 0) {
    std::lock_guard<std::mutex> lock(mutex_);
    done_cv_.notify_one();
  }
}

void ThreadPool::ParallelFor(int n, int grain, const Job& fn) {
  if (n <= 0) return;
  grain = std::max(grain, 1);
  if (n / grain >= kMaxPieces) grain = n / (kMaxPieces - 1) + 1;  // pieces must fit 16 bits
  const int pieces = (n + grain - 1) / grain;
  const int T = num_threads();
  if (T == 1 || pieces == 1) {
    fn(0, n, 0);
    return;
  }
  job_ = &fn;
  job_n_ = n;
  job_grain_ = grain;
  job_pieces_ = pieces;
  error_ = nullptr;
  for (int t = 0; t < T; ++t) done_[t].pieces.store(0, std::memory_order_relaxed);
  const std::uint32_t gen = static_cast<std::uint32_t>(generation_.load() + 1);
  for (int t = 0; t < T; ++t) {
    ranges_[t].word.store(Word(gen, pieces * t / T, pieces * (t + 1) / T),
                          std::memory_order_relaxed);
  }
  generation_.store(gen);  // seq_cst: publishes the job and pairs with sleepers_ below
  if (pieces >= kWakePieces && sleepers_.load() > 0) {
    std::lock_guard<std::mutex> lock(mutex_);
    start_cv_.notify_all();
  }
  Work(0, gen);
  auto done = [&] { return AllDone(); };
  if (!SpinUntil(spin_, done)) {
    std::unique_lock<std::mutex> lock(mutex_);
    done_cv_.wait(lock, done);
  }
  std::lock_guard<std::mutex> lock(mutex_);
  job_ = nullptr;
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

void ThreadPool::WorkerLoop(int thread) {
  std::uint64_t seen = 0;
  for (;;) {
    auto ready = [&] { return stop_.load() || generation_.load() != seen; };
    if (!SpinUntil(spin_, ready)) {
      std::unique_lock<std::mutex> lock(mutex_);
      sleepers_.fetch_add(1);  // seq_cst: the caller reads it after publishing a job
      start_cv_.wait(lock, ready);
      sleepers_.fetch_sub(1);
    }
    if (stop_.load()) return;
    seen = generation_.load();
    Work(thread, static_cast<std::uint32_t>(seen));
  }
}

}  // namespace sim
