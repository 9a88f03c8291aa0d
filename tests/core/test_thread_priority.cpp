#include <algorithm>
#include <thread>

#include <gtest/gtest.h>

#include "footfall/core/thread_priority.hpp"

using namespace footfall;

TEST(ThreadPriority, LoweringOneThreadLeavesTheOthersAndIsInheritedByItsWorkers) {
  const int caller_before = currentThreadNice();
  int lowered = -100, inherited = -100;
  bool ok = false;
  std::thread t([&] {
    const int before = currentThreadNice();
    ok = lowerCurrentThreadPriority(3);
    lowered = currentThreadNice() - before;
    std::thread worker([&] { inherited = currentThreadNice() - before; });
    worker.join();
  });
  t.join();
  ASSERT_TRUE(ok);
  const int expected = std::min(3, 19 - caller_before);
  EXPECT_EQ(lowered, expected);
  EXPECT_EQ(inherited, expected);
  EXPECT_EQ(currentThreadNice(), caller_before);  // the calling thread is untouched
  EXPECT_TRUE(lowerCurrentThreadPriority(0));     // no change asked: nothing to refuse
  EXPECT_EQ(currentThreadNice(), caller_before);
}
