#pragma once
// Per-stage timing statistics for reports (metrics.json stage_ms). Thread-safe; a ScopedTimer
// records one sample into a Profiler when it leaves scope.

#include <chrono>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace footfall {

struct StageStats {
  std::size_t count = 0;
  double mean_ms = 0, p50_ms = 0, p95_ms = 0, max_ms = 0, total_ms = 0;
};

/// Percentile by linear interpolation between order statistics (q in [0, 1]); NaN when empty.
double percentile(std::vector<double> values, double q);
StageStats computeStats(const std::vector<double>& samples_ms);

class Profiler {
 public:
  void record(const std::string& stage, double duration_ms);
  StageStats stats(const std::string& stage) const;
  std::vector<double> samples(const std::string& stage) const;
  std::vector<std::string> stages() const;
  void clear();
  /// {"stage": {"count":..,"mean":..,"p50":..,"p95":..,"max":..,"total":..}, ...} in ms.
  nlohmann::json toJson() const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::vector<double>> samples_;
};

class ScopedTimer {
 public:
  ScopedTimer(Profiler& profiler, std::string stage)
      : profiler_(&profiler), stage_(std::move(stage)), start_(std::chrono::steady_clock::now()) {}
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;
  ~ScopedTimer() { stop(); }

  double elapsedMs() const;
  /// Records now instead of at scope exit; returns the duration. Later calls do nothing.
  double stop();

 private:
  Profiler* profiler_;
  std::string stage_;
  std::chrono::steady_clock::time_point start_;
  bool stopped_ = false;
  double recorded_ms_ = 0;
};

}  // namespace footfall
