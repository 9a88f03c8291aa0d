#include "footfall/core/memory.hpp"

#include <cstdlib>
#include <cstring>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace footfall {

bool retainFreedHeapMemory() {
  const char* keep_defaults = std::getenv("FOOTFALL_MALLOC_DEFAULTS");
  if (keep_defaults && std::strcmp(keep_defaults, "1") == 0) return false;
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
  // 32 MiB is the largest mmap threshold glibc accepts on 64-bit targets (HEAP_MAX_SIZE / 2).
  constexpr int kMmapThresholdBytes = 32 << 20;
  constexpr int kTrimThresholdBytes = 1 << 30;
  const bool mmap_ok = mallopt(M_MMAP_THRESHOLD, kMmapThresholdBytes) == 1;
  const bool trim_ok = mallopt(M_TRIM_THRESHOLD, kTrimThresholdBytes) == 1;
  return mmap_ok && trim_ok;
#else
  return false;
#endif
}

}  // namespace footfall
