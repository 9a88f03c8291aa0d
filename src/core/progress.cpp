#include "footfall/core/progress.hpp"

#include <algorithm>

#include <fmt/format.h>
#include <unistd.h>

namespace footfall {

ProgressBar::ProgressBar(std::string label, std::size_t total, bool enabled)
    : label_(std::move(label)), total_(total), enabled_(enabled), tty_(::isatty(STDERR_FILENO) == 1) {}

ProgressBar::~ProgressBar() { finish(); }

std::string ProgressBar::render(const std::string& label, std::size_t done, std::size_t total, int width) {
  const double fraction = total == 0 ? 1.0 : std::min(1.0, static_cast<double>(done) / static_cast<double>(total));
  const int filled = static_cast<int>(fraction * width + 1e-9);
  return fmt::format("{} [{}{}] {:3d}% {}/{}", label, std::string(filled, '#'), std::string(width - filled, ' '),
                     static_cast<int>(fraction * 100 + 1e-9), done, total);
}

void ProgressBar::set(std::size_t done) {
  done_ = std::min(done, total_);
  if (!enabled_ || finished_) return;
  if (tty_) {
    const auto now = std::chrono::steady_clock::now();
    if (done_ < total_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    std::fprintf(stderr, "\r%s", render(label_, done_, total_).c_str());
    std::fflush(stderr);
  } else {
    const int decile = total_ == 0 ? 10 : static_cast<int>(10 * done_ / total_);
    if (decile > last_decile_) {
      last_decile_ = decile;
      std::fprintf(stderr, "%s\n", render(label_, done_, total_).c_str());
    }
  }
}

void ProgressBar::finish() {
  if (finished_) return;
  if (enabled_ && tty_) {
    std::fprintf(stderr, "\r%s\n", render(label_, done_, total_).c_str());
    std::fflush(stderr);
  }
  finished_ = true;
}

}  // namespace footfall
