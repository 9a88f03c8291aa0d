#pragma once
// A progress bar on stderr for long work. It animates only when stderr is a terminal; in logs
// (CI, pipes) it prints at most one line per 10% so the log stays readable.

#include <chrono>
#include <cstdio>
#include <string>

namespace footfall {

class ProgressBar {
 public:
  ProgressBar(std::string label, std::size_t total, bool enabled = true);
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  ~ProgressBar();

  void advance(std::size_t n = 1) { set(done_ + n); }
  void set(std::size_t done);
  void finish();
  std::size_t done() const { return done_; }

  /// Rendered bar for `done` of `total` (exposed for tests), e.g. "fuse [#####     ]  50% 5/10".
  static std::string render(const std::string& label, std::size_t done, std::size_t total, int width = 30);

 private:
  std::string label_;
  std::size_t total_;
  std::size_t done_ = 0;
  bool enabled_;
  bool tty_;
  bool finished_ = false;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point last_draw_{};
};

}  // namespace footfall
