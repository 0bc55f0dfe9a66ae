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

// Every index exactly once, chunk c on its own thread, for spinning and non-spinning pools,
// including jobs issued after the workers have gone to sleep.
TEST(ThreadPoolTest, CoversEveryIndexOnceInContiguousChunks) {
  for (microseconds spin : {microseconds(0), ThreadPool::kDefaultSpin}) {
    for (int threads : {1, 2, 3}) {
      ThreadPool pool(threads, spin);
      for (int round = 0; round < 300; ++round) {
        if (round % 100 == 99) std::this_thread::sleep_for(std::chrono::milliseconds(2));
        const int n = 1 + round % 17;
        std::vector<std::atomic<int>> hits(n);
        std::vector<std::thread::id> owner(n);
        pool.ParallelFor(n, [&](int b, int e) {
          for (int i = b; i < e; ++i) {
            hits[i].fetch_add(1);
            owner[i] = std::this_thread::get_id();
          }
        });
        for (int i = 0; i < n; ++i) ASSERT_EQ(hits[i].load(), 1) << "index " << i;
        // Contiguous chunks: indices of one thread form one run; chunk 0 is the caller's.
        EXPECT_EQ(owner[0], std::this_thread::get_id());
        int runs = 1;
        for (int i = 1; i < n; ++i) runs += owner[i] != owner[i - 1] ? 1 : 0;
        EXPECT_EQ(runs, std::min(n, threads)) << "n " << n << " threads " << threads;
      }
    }
  }
}

TEST(ThreadPoolTest, RethrowsWorkerAndCallerExceptionsAndStaysUsable) {
  ThreadPool pool(2);
  EXPECT_THROW(pool.ParallelFor(2, [](int b, int) {
    if (b == 1) throw std::runtime_error("worker");
  }), std::runtime_error);
  EXPECT_THROW(pool.ParallelFor(2, [](int b, int) {
    if (b == 0) throw std::logic_error("caller");
  }), std::logic_error);
  std::atomic<int> sum{0};
  pool.ParallelFor(10, [&](int b, int e) { sum += e - b; });
  EXPECT_EQ(sum.load(), 10);
  EXPECT_THROW(ThreadPool(0), std::invalid_argument);
}

}  // namespace
}  // namespace sim
