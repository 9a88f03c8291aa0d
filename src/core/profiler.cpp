#include "footfall/core/profiler.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

namespace footfall {

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, values.size() - 1);
  const double t = pos - static_cast<double>(lo);
  return values[lo] * (1.0 - t) + values[hi] * t;
}

StageStats computeStats(const std::vector<double>& samples) {
  StageStats s;
  s.count = samples.size();
  if (samples.empty()) return s;
  for (double v : samples) {
    s.total_ms += v;
    s.max_ms = std::max(s.max_ms, v);
  }
  s.mean_ms = s.total_ms / static_cast<double>(s.count);
  s.p50_ms = percentile(samples, 0.5);
  s.p95_ms = percentile(samples, 0.95);
  return s;
}

void Profiler::record(const std::string& stage, double duration_ms) {
  std::lock_guard lock(mutex_);
  samples_[stage].push_back(duration_ms);
}

StageStats Profiler::stats(const std::string& stage) const { return computeStats(samples(stage)); }

std::vector<double> Profiler::samples(const std::string& stage) const {
  std::lock_guard lock(mutex_);
  auto it = samples_.find(stage);
  return it == samples_.end() ? std::vector<double>{} : it->second;
}

std::vector<std::string> Profiler::stages() const {
  std::lock_guard lock(mutex_);
  std::vector<std::string> out;
  for (const auto& [name, _] : samples_) out.push_back(name);
  return out;
}

void Profiler::clear() {
  std::lock_guard lock(mutex_);
  samples_.clear();
}

nlohmann::json Profiler::toJson() const {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& stage : stages()) {
    const StageStats s = stats(stage);
    out[stage] = {{"count", s.count}, {"mean", s.mean_ms}, {"p50", s.p50_ms},
                  {"p95", s.p95_ms},  {"max", s.max_ms},   {"total", s.total_ms}};
  }
  return out;
}

double ScopedTimer::elapsedMs() const {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
}

double ScopedTimer::stop() {
  if (stopped_) return recorded_ms_;
  stopped_ = true;
  recorded_ms_ = elapsedMs();
  profiler_->record(stage_, recorded_ms_);
  return recorded_ms_;
}

}  // namespace footfall
