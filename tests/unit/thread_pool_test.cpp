// The thread pool runs every block exactly once, whatever the thread and
// block counts, hands an exception from any thread back to the caller and
// keeps working after one.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include "engine/core/thread_pool.hpp"

namespace demlab {
namespace {

TEST(ThreadPool, EveryBlockRunsExactlyOnce) {
  for (int threads : {1, 2, 3, 5}) {
    ThreadPool pool(threads);
    EXPECT_EQ(pool.size(), threads);
    for (int blocks : {0, 1, 2, 3, 7, 64, 1000}) {
      std::vector<std::atomic<int>> runs(blocks);
      for (int repeat = 0; repeat < 20; ++repeat) pool.run(blocks, [&](int b) { runs[b].fetch_add(1); });
      for (int b = 0; b < blocks; ++b) ASSERT_EQ(runs[b].load(), 20) << threads << " threads, block " << b << "/" << blocks;
    }
  }
}

TEST(ThreadPool, AnExceptionOnAnyThreadReachesTheCaller) {
  ThreadPool pool(2);
  for (int bad : {0, 9}) {  // block 0 runs on the caller, block 9 of 10 on the worker
    std::atomic<int> ran{0};
    EXPECT_THROW(pool.run(10,
                          [&](int b) {
                            ran.fetch_add(1);
                            if (b == bad) throw std::runtime_error("block failed");
                          }),
                 std::runtime_error);
    EXPECT_EQ(ran.load(), 10) << "the other blocks still run";
  }
  std::atomic<int> after{0};
  pool.run(4, [&](int) { after.fetch_add(1); });
  EXPECT_EQ(after.load(), 4);
}

// The caller finishes a pass without waiting for a worker that claimed
// nothing, so a worker may wake for a pass that is already over while the
// next one is under way. Each pass here writes its own number into every
// block; a worker that ran a block of one pass with another pass's function
// would leave a wrong number or a block run twice. Short passes of 2-3
// blocks on 2 threads, the occasional slow block, make late workers common.
TEST(ThreadPool, ALateWorkerNeverRunsAnotherPassesBlocks) {
  ThreadPool pool(2);
  constexpr int kMaxBlocks = 3;
  std::vector<std::atomic<int>> pass_of(kMaxBlocks), runs(kMaxBlocks);
  for (int pass = 1; pass <= 20000; ++pass) {
    const int blocks = 2 + pass % 2;
    for (int b = 0; b < blocks; ++b) runs[b].store(0);
    pool.run(blocks, [&, pass](int b) {
      if (pass % 97 == 0) std::this_thread::sleep_for(std::chrono::microseconds(200));
      pass_of[b].store(pass);
      runs[b].fetch_add(1);
    });
    for (int b = 0; b < blocks; ++b) {
      ASSERT_EQ(runs[b].load(), 1) << "pass " << pass << ", block " << b;
      ASSERT_EQ(pass_of[b].load(), pass) << "pass " << pass << ", block " << b;
    }
  }
}

TEST(ThreadPool, DefaultThreadsAreAtLeastOne) {
  const int saved = default_threads();
  set_default_threads(0);
  EXPECT_EQ(default_threads(), 1);
  set_default_threads(3);
  EXPECT_EQ(default_threads(), 3);
  set_default_threads(saved);
}

}  // namespace
}  // namespace demlab
