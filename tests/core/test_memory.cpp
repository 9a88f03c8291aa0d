#include <sys/resource.h>

#include <cstddef>
#include <memory>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "footfall/core/memory.hpp"

using namespace footfall;

namespace {

long minorFaults() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_minflt;
}

/// One "frame" of work: several buffers of a few MiB, every page written, all freed again (the
/// pattern of a segmentation or a fusion step). Returns the minor page faults it took.
long frameFaults(std::size_t buffers, std::size_t bytes_each) {
  const long before = minorFaults();
  std::vector<std::unique_ptr<char[]>> held;
  for (std::size_t b = 0; b < buffers; ++b) {
    held.emplace_back(new char[bytes_each]);
    for (std::size_t i = 0; i < bytes_each; i += 4096) held.back()[i] = static_cast<char>(i);
  }
  held.clear();
  return minorFaults() - before;
}

}  // namespace

TEST(Memory, RepeatedFramesReuseTheHeapInsteadOfFaultingPagesIn) {
  if (!retainFreedHeapMemory()) GTEST_SKIP() << "allocator settings do not apply here (not glibc, or malloc is replaced)";
  constexpr std::size_t kBuffers = 8, kBytes = 2u << 20;  // 16 MiB per frame
  constexpr long kPagesPerFrame = static_cast<long>(kBuffers * kBytes / 4096);
  auto steadyFaults = [&] {
    frameFaults(kBuffers, kBytes);  // the first frame grows the heap
    long faults = 0;
    for (int frame = 0; frame < 10; ++frame) faults += frameFaults(kBuffers, kBytes);
    return faults;
  };
  // With glibc's defaults each frame maps fresh pages (about kPagesPerFrame faults); retained,
  // the later frames find their pages resident.
  EXPECT_LT(steadyFaults(), kPagesPerFrame) << "the main thread's frames fault their buffers in again";
  long worker_faults = -1;
  std::thread worker([&] { worker_faults = steadyFaults(); });
  worker.join();
  EXPECT_LT(worker_faults, kPagesPerFrame) << "a worker thread's frames fault their buffers in again";
}

TEST(Memory, TheEnvironmentKeepsTheAllocatorsDefaults) {
  setenv("FOOTFALL_MALLOC_DEFAULTS", "1", 1);
  EXPECT_FALSE(retainFreedHeapMemory());
  unsetenv("FOOTFALL_MALLOC_DEFAULTS");
}
