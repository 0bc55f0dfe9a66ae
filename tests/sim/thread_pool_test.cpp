#include "sim/thread_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

namespace sim {
namespace {

using std::chrono::microseconds;

// Every index exactly once, in pieces of the grain, on a thread whose number is consistent,
// for spinning and non-spinning pools, small and large jobs, including jobs posted after the
// workers have gone to sleep.
TEST(ThreadPoolTest, RunsEveryIndexOnceInPiecesOfTheGrain) {
  for (microseconds spin : {microseconds(0), ThreadPool::kDefaultSpin}) {
    for (int threads : {1, 2, 3}) {
      ThreadPool pool(threads, spin);
      std::atomic<int> used_workers{0};
      for (int round = 0; round < 400; ++round) {
        if (round % 100 == 99) std::this_thread::sleep_for(std::chrono::milliseconds(2));
        const int n = 1 + (round * 37) % 300, grain = 1 + round % 5;
        std::vector<std::atomic<int>> hits(n);
        std::vector<int> thread_of(n, -1);
        std::atomic<int> bad_piece{0};
        const std::thread::id caller = std::this_thread::get_id();
        pool.ParallelFor(n, grain, [&](int b, int e, int t) {
          if (b % grain != 0 || (e - b != grain && e != n)) bad_piece = 1;
          for (int i = b; i < e; ++i) {
            hits[i].fetch_add(1);
            thread_of[i] = t;
          }
          // Spread the work over time so that workers get a share.
          const auto until = std::chrono::steady_clock::now() + microseconds(2);
          while (std::chrono::steady_clock::now() < until) {
          }
          // Thread 0 is the caller, the others are not.
          if ((t == 0) != (std::this_thread::get_id() == caller)) bad_piece = 2;
        });
        ASSERT_EQ(bad_piece.load(), 0) << "n " << n << " grain " << grain;
        for (int i = 0; i < n; ++i) {
          ASSERT_EQ(hits[i].load(), 1) << "index " << i;
          ASSERT_GE(thread_of[i], 0);
          ASSERT_LT(thread_of[i], threads);
          if (thread_of[i] > 0) used_workers = 1;
        }
      }
      // A loaded machine may not have run a worker during those short jobs: give it longer
      // ones (up to ~1 s in all) before concluding that workers never take part.
      for (int attempt = 0; threads > 1 && used_workers == 0 && attempt < 100; ++attempt) {
        pool.ParallelFor(64, 1, [&](int, int, int t) {
          if (t > 0) used_workers = 1;
          std::this_thread::sleep_for(microseconds(150));
        });
      }
      if (threads > 1) EXPECT_GT(used_workers.load(), 0) << "the workers never took a piece";
    }
  }
}

TEST(ThreadPoolTest, RethrowsAnExceptionAfterAllPiecesAndStaysUsable) {
  ThreadPool pool(2);
  std::atomic<int> ran{0};
  // Piece 5 throws, on whichever thread; every other piece still runs.
  EXPECT_THROW(pool.ParallelFor(40, 1, [&](int b, int, int) {
    ran += 1;
    if (b == 5) throw std::runtime_error("piece 5");
  }), std::runtime_error);
  EXPECT_EQ(ran.load(), 40);
  std::atomic<int> sum{0};
  pool.ParallelFor(10, 3, [&](int b, int e, int) { sum += e - b; });
  EXPECT_EQ(sum.load(), 10);
  EXPECT_THROW(ThreadPool(0), std::invalid_argument);
}

}  // namespace
}  // namespace sim
