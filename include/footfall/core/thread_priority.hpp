#pragma once
// Scheduling niceness of the calling thread. On Linux a thread's nice value is its own and the
// threads it starts afterwards inherit it, so lowering a pipeline's thread lowers its workers.

namespace footfall {

/// Makes the calling thread `increment` steps nicer (a smaller share of contended cores), at
/// most to the system's limit 19. Returns false, changing nothing, where the system refuses.
bool lowerCurrentThreadPriority(int increment);

/// The calling thread's nice value (0 for a normal thread).
int currentThreadNice();

}  // namespace footfall
