// The thread pool (src/internal/parallel_for.h): every item runs exactly
// once, the error of the lowest failing item is the one rethrown, nested
// loops run, and the thread-count setting is honoured.
#include "internal/parallel_for.h"

#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "covgame/common/threads.h"

namespace covgame::internal {
namespace {

// Restores the default thread count when a test ends.
class ParallelForTest : public ::testing::Test {
 protected:
  void TearDown() override { SetThreadCount(0); }
};

TEST_F(ParallelForTest, EveryItemRunsExactlyOnce) {
  for (const int threads : {1, 2, 4, 7}) {
    SetThreadCount(threads);
    for (const int n : {0, 1, 5, 64, 1000}) {
      for (const int chunk : {1, 3, 64}) {
        std::vector<std::atomic<int>> hits(static_cast<std::size_t>(n));
        ParallelFor(n, chunk, 1, [&](int begin, int end) {
          EXPECT_LE(end - begin, chunk);
          for (int i = begin; i < end; ++i) ++hits[static_cast<std::size_t>(i)];
        });
        for (int i = 0; i < n; ++i) ASSERT_EQ(hits[static_cast<std::size_t>(i)], 1) << i;
      }
    }
  }
}

TEST_F(ParallelForTest, UsesSeveralThreadsWhenAsked) {
  SetThreadCount(4);
  std::mutex mutex;
  std::set<std::thread::id> ids;
  ParallelFor(400, 1, 1, [&](int, int) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    std::lock_guard<std::mutex> lock(mutex);
    ids.insert(std::this_thread::get_id());
  });
  EXPECT_GT(ids.size(), 1u);
  EXPECT_LE(ids.size(), 4u);
  SetThreadCount(1);
  ids.clear();
  ParallelFor(400, 1, 1, [&](int, int) {
    std::lock_guard<std::mutex> lock(mutex);
    ids.insert(std::this_thread::get_id());
  });
  EXPECT_EQ(ids, std::set<std::thread::id>{std::this_thread::get_id()});
}

TEST_F(ParallelForTest, FewItemsPerThreadRunOnTheCaller) {
  SetThreadCount(4);
  std::set<std::thread::id> ids;
  ParallelFor(100, 1, 128, [&](int, int) { ids.insert(std::this_thread::get_id()); });
  EXPECT_EQ(ids, std::set<std::thread::id>{std::this_thread::get_id()});
}

TEST_F(ParallelForTest, RethrowsTheLowestFailingItem) {
  for (const int threads : {1, 2, 4}) {
    SetThreadCount(threads);
    for (int trial = 0; trial < 20; ++trial) {
      try {
        ParallelFor(1000, 7, 1, [&](int begin, int end) {
          for (int i = begin; i < end; ++i) {
            if (i == 333 || i == 334 || i == 900) throw std::runtime_error(std::to_string(i));
          }
        });
        FAIL() << "no exception";
      } catch (const std::runtime_error& error) {
        EXPECT_STREQ(error.what(), "333") << threads << " threads";
      }
    }
  }
}

TEST_F(ParallelForTest, NestedLoopsRunSerially) {
  SetThreadCount(3);
  std::atomic<long> sum{0};
  ParallelFor(30, 1, 1, [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      ParallelFor(100, 10, 1, [&](int b, int e) {
        for (int k = b; k < e; ++k) sum += k;
      });
    }
  });
  EXPECT_EQ(sum, 30L * 4950L);
}

TEST_F(ParallelForTest, ThreadCountSetting) {
  SetThreadCount(3);
  EXPECT_EQ(ThreadCount(), 3);
  SetThreadCount(0);
  EXPECT_GE(ThreadCount(), 1);
  EXPECT_THROW(SetThreadCount(-1), std::invalid_argument);
  EXPECT_THROW(SetThreadCount(100000), std::invalid_argument);
}

}  // namespace
}  // namespace covgame::internal
