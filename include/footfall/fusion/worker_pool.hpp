#pragma once
// A fixed set of worker threads for the fusion hot paths. Work is handed over as a plain
// function pointer + context so that dispatching a frame allocates nothing (issue requirement:
// no per-frame heap allocation during integration).

#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

namespace footfall::fusion {

class WorkerPool {
 public:
  explicit WorkerPool(int threads);
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;
  ~WorkerPool();

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  /// Calls fn(ctx, worker) once on every worker (worker in [0, threads())), the calling thread
  /// being worker 0, and returns when all have finished. Callers on several threads (the
  /// perception thread's raycast, a planner's heightmap snapshot) are served one at a time;
  /// fn must not call run() itself.
  void run(void (*fn)(void* ctx, int worker), void* ctx);

  /// Convenience: f(worker) on every worker; f is taken by reference, nothing is allocated.
  template <class F>
  void forEachWorker(F& f) {
    run([](void* ctx, int worker) { (*static_cast<F*>(ctx))(worker); }, &f);
  }

 private:
  void loop(int worker);

  std::vector<std::thread> workers_;
  std::mutex run_mutex_;  ///< one run() at a time
  std::mutex mutex_;
  std::condition_variable start_cv_, done_cv_;
  void (*fn_)(void*, int) = nullptr;
  void* ctx_ = nullptr;
  unsigned long generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
};

}  // namespace footfall::fusion
