#include "footfall/closedloop/batch.hpp"

#include <algorithm>
#include <cctype>
#include <map>
#include <set>

#include <fmt/format.h>

#include "footfall/closedloop/walk.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/json.hpp"
#include "footfall/sim/course.hpp"
#include "footfall/sim/reference_path.hpp"

namespace footfall::closedloop {
namespace {

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> items;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    items.push_back(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  for (auto& s : items) {
    s.erase(0, s.find_first_not_of(" \t"));
    s.erase(s.find_last_not_of(" \t") + 1);
  }
  return items;
}

int parseSeed(const std::string& s, const std::string& text) {
  if (s.empty() || s.size() > 9 || !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; }))
    fail(ErrorCategory::Input, "--seeds '{}': '{}' is not a non-negative integer", text, s);
  return std::stoi(s);
}

std::string safeName(const std::string& course) {
  std::string name = std::filesystem::path(course).stem().string();
  for (char& c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_')) c = '_';
  return name.empty() ? "course" : name;
}

}  // namespace

std::vector<int> parseSeedList(const std::string& text) {
  std::vector<int> seeds;
  std::set<int> seen;
  for (const std::string& item : split(text)) {
    const std::size_t dash = item.find('-');
    int lo = 0, hi = 0;
    if (dash == std::string::npos) {
      lo = hi = parseSeed(item, text);
    } else {
      lo = parseSeed(item.substr(0, dash), text);
      hi = parseSeed(item.substr(dash + 1), text);
      if (hi < lo) fail(ErrorCategory::Input, "--seeds '{}': range {} runs backwards", text, item);
    }
    if (hi - lo > 10000 || seen.size() + static_cast<std::size_t>(hi - lo) > 10000)
      fail(ErrorCategory::Input, "--seeds '{}': more than 10000 seeds", text);
    for (int s = lo; s <= hi; ++s)
      if (seen.insert(s).second) seeds.push_back(s);
  }
  return seeds;
}

std::vector<std::string> parseNameList(const std::string& text, const std::string& what) {
  std::vector<std::string> names = split(text);
  for (const auto& n : names)
    if (n.empty()) fail(ErrorCategory::Input, "{} '{}': empty item", what, text);
  return names;
}

std::vector<BatchRun> batchRuns(const std::vector<std::string>& courses, const std::vector<int>& seeds,
                                const std::vector<std::string>& perceptions) {
  std::vector<BatchRun> runs;
  std::set<std::string> folders;
  for (const auto& course : courses)
    for (const int seed : seeds)
      for (const auto& perception : perceptions) {
        BatchRun r{course, seed, perception, fmt::format("{}-s{}-{}", safeName(course), seed, perception)};
        // Two course paths with the same file name must not share a folder.
        for (int k = 2; !folders.insert(r.folder).second; ++k) r.folder = fmt::format("{}-s{}-{}-{}", safeName(course), seed, perception, k);
        runs.push_back(std::move(r));
      }
  return runs;
}

Json batchSummaryJson(const std::vector<BatchRow>& rows) {
  Json runs = Json::array();
  struct Group {
    int runs = 0, completed = 0, unsafe = 0, stops = 0, late = 0;
    double latency_p50_max = 0, latency_max = 0;
  };
  std::map<std::pair<std::string, std::string>, Group> groups;
  for (const auto& row : rows) {
    const auto& m = row.metrics;
    Json j = {{"course", row.run.course},
              {"seed", row.run.seed},
              {"perception", row.run.perception},
              {"folder", row.run.folder},
              {"completed", m.completed},
              {"steps", m.steps},
              {"unsafe_steps", m.unsafe_steps},
              {"stops", m.stops},
              {"late_plans", m.late_plans},
              {"distance_m", m.distance_m},
              {"sim_time_s", m.sim_time_s},
              {"wall_time_s", m.wall_time_s},
              {"latency_ms", {{"p50", m.latency_ms.p50_ms}, {"p95", m.latency_ms.p95_ms}, {"max", m.latency_ms.max_ms}}},
              {"state_drift_m", m.state_drift_m},
              {"halt_reason", row.halt_reason}};
    if (m.map_error_m) j["map_error_m"] = {{"mean", m.map_error_m->mean_m}, {"std", m.map_error_m->std_m}, {"p95", m.map_error_m->p95_m}};
    runs.push_back(std::move(j));
    Group& g = groups[{row.run.course, row.run.perception}];
    ++g.runs;
    g.completed += m.completed ? 1 : 0;
    g.unsafe += m.unsafe_steps;
    g.stops += m.stops;
    g.late += m.late_plans;
    g.latency_p50_max = std::max(g.latency_p50_max, m.latency_ms.p50_ms);
    g.latency_max = std::max(g.latency_max, m.latency_ms.max_ms);
  }
  Json group_rows = Json::array();
  for (const auto& [key, g] : groups)
    group_rows.push_back({{"course", key.first},
                          {"perception", key.second},
                          {"runs", g.runs},
                          {"completed", g.completed},
                          {"unsafe_steps", g.unsafe},
                          {"stops", g.stops},
                          {"late_plans", g.late},
                          {"worst_latency_p50_ms", g.latency_p50_max},
                          {"latency_max_ms", g.latency_max}});
  return {{"format", "footfall-walk-batch"}, {"version", 1}, {"runs", runs}, {"groups", group_rows}};
}

std::string batchSummaryMarkdown(const std::vector<BatchRow>& rows) {
  const Json j = batchSummaryJson(rows);
  std::string md = "| course | seed | perception | completed | steps | unsafe | stops | late | distance m | sim s | latency p50 / max ms | map error mean / std / p95 mm | halt |\n"
                   "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : j["runs"]) {
    std::string map_error = "-";
    if (r.contains("map_error_m"))
      map_error = fmt::format("{:+.1f} / {:.1f} / {:.1f}", 1e3 * r["map_error_m"]["mean"].get<double>(),
                              1e3 * r["map_error_m"]["std"].get<double>(), 1e3 * r["map_error_m"]["p95"].get<double>());
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {:.2f} | {:.1f} | {:.0f} / {:.0f} | {} | {} |\n", r["course"].get<std::string>(),
                      r["seed"].get<int>(), r["perception"].get<std::string>(), r["completed"].get<bool>() ? "yes" : "**no**",
                      r["steps"].get<int>(), r["unsafe_steps"].get<int>(), r["stops"].get<int>(), r["late_plans"].get<int>(),
                      r["distance_m"].get<double>(), r["sim_time_s"].get<double>(), r["latency_ms"]["p50"].get<double>(),
                      r["latency_ms"]["max"].get<double>(), map_error, r["halt_reason"].get<std::string>());
  }
  md += "\n| course | perception | completed | unsafe steps | stops | late plans | worst p50 latency ms | max latency ms |\n"
        "|---|---|---|---|---|---|---|---|\n";
  for (const auto& g : j["groups"])
    md += fmt::format("| {} | {} | {} / {} | {} | {} | {} | {:.0f} | {:.0f} |\n", g["course"].get<std::string>(), g["perception"].get<std::string>(),
                      g["completed"].get<int>(), g["runs"].get<int>(), g["unsafe_steps"].get<int>(), g["stops"].get<int>(),
                      g["late_plans"].get<int>(), g["worst_latency_p50_ms"].get<double>(), g["latency_max_ms"].get<double>());
  return md;
}

std::vector<BatchRow> runBatch(const std::vector<BatchRun>& runs, const BatchOptions& options) {
  namespace fs = std::filesystem;
  if (runs.empty()) fail(ErrorCategory::Input, "the batch has no runs");
  std::error_code ec;
  if (fs::exists(options.out, ec)) {
    if (!fs::is_directory(options.out, ec)) fail(ErrorCategory::Io, "output '{}' exists and is not a folder", options.out.string());
    if (!fs::is_empty(options.out, ec) && !fs::exists(options.out / "summary.json", ec))
      fail(ErrorCategory::Io, "refusing to write into '{}': it is not empty and not an earlier batch folder (no summary.json)",
           options.out.string());
  }
  // Load every course first: a typo in the last name must not cost the first runs' time.
  std::vector<sim::Course> courses;
  for (const auto& run : runs)
    courses.push_back(sim::loadCourse(run.course, options.courses_dir, run.seed, options.config.sim.difficulty,
                                      options.config.robot));
  fs::create_directories(options.out, ec);
  if (ec) fail(ErrorCategory::Io, "cannot create output folder '{}': {}", options.out.string(), ec.message());

  std::vector<BatchRow> rows;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    SimWalkOptions walk;
    walk.config = options.config;
    walk.config.sim.course = runs[i].course;
    walk.config.sim.seed = runs[i].seed;
    walk.perception = runs[i].perception;
    const SimWalkOutcome outcome = runSimWalk(courses[i], walk);
    writeRunFolder(options.out / runs[i].folder, outcome.record);
    rows.push_back({runs[i], outcome.record.metrics, outcome.walk.halt_reason});
    writeJsonFile(options.out / "summary.json", batchSummaryJson(rows));
    writeTextFileAtomic(options.out / "summary.md", batchSummaryMarkdown(rows));
    if (options.on_run) options.on_run(i, runs.size(), rows.back());
  }
  return rows;
}

}  // namespace footfall::closedloop
