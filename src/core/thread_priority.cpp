#include "footfall/core/thread_priority.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>

namespace footfall {
namespace {

id_t currentThreadId() { return static_cast<id_t>(::syscall(SYS_gettid)); }

}  // namespace

int currentThreadNice() {
  errno = 0;
  const int nice = ::getpriority(PRIO_PROCESS, currentThreadId());
  return errno == 0 ? nice : 0;
}

bool lowerCurrentThreadPriority(int increment) {
  if (increment <= 0) return true;
  const int target = std::min(19, currentThreadNice() + increment);
  return ::setpriority(PRIO_PROCESS, currentThreadId(), target) == 0;
}

}  // namespace footfall
