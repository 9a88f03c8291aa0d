#pragma once
// Many closed-loop walks in one go (`footfall walk --batch`): every course x seed x perception,
// each written as its own run folder, and a summary table of all of them (summary.json +
// summary.md) for the results documents.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "footfall/footfall_config.hpp"
#include "footfall/io/run_record.hpp"

namespace footfall::closedloop {

/// "1-20", "3", "1,4,9-12" -> the seeds in order, without repeats. Error(Input) naming the
/// text for anything else (empty, reversed ranges, negative numbers, more than 10000 seeds).
std::vector<int> parseSeedList(const std::string& text);
/// "a,b,c" -> {"a", "b", "c"}; Error(Input) naming `what` for an empty list or item.
std::vector<std::string> parseNameList(const std::string& text, const std::string& what);

struct BatchRun {
  std::string course;      ///< preset name or course YAML path
  int seed = 1;
  std::string perception;  ///< stereo | gt
  std::string folder;      ///< run folder name inside the batch folder
};

/// Every combination, in course, seed, perception order.
std::vector<BatchRun> batchRuns(const std::vector<std::string>& courses, const std::vector<int>& seeds,
                                const std::vector<std::string>& perceptions);

struct BatchRow {
  BatchRun run;
  io::RunMetrics metrics;
  std::string halt_reason;
};

/// summary.json: {"runs": [...], "groups": [per course and perception: runs, completed,
/// unsafe_steps, stops, late_plans, latency p50/max]}.
Json batchSummaryJson(const std::vector<BatchRow>& rows);
/// summary.md: one row per run, then one per course and perception.
std::string batchSummaryMarkdown(const std::vector<BatchRow>& rows);

struct BatchOptions {
  Config config;  ///< base configuration; each run sets sim.course and sim.seed
  std::filesystem::path out;
  std::filesystem::path courses_dir;  ///< where preset names are looked up (configs/courses)
  /// After every finished run: its index (from 0), the number of runs and its row.
  std::function<void(std::size_t, std::size_t, const BatchRow&)> on_run;
};

/// Runs every walk, writing out/<folder>/ for each and out/summary.{json,md} after each run (so an
/// interrupted batch keeps what it finished). Courses are all loaded before the first walk, so an
/// unknown name fails at once. `out` must be missing, empty or an earlier batch folder (it has
/// summary.json); anything else is refused with Error(Io).
std::vector<BatchRow> runBatch(const std::vector<BatchRun>& runs, const BatchOptions& options);

}  // namespace footfall::closedloop
