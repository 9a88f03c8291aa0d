#include "footfall/io/run_record.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "footfall/core/error.hpp"
#include "footfall/io/heightmap_io.hpp"
#include "footfall/io/regions_json.hpp"

namespace footfall::io {
namespace {

constexpr const char* kFootstepsFormat = "footfall-footsteps";
constexpr int kFootstepsVersion = 1;

double numberOr(const Json& j, const char* key, double fallback, const std::string& where) {
  if (!j.contains(key) || j[key].is_null()) return fallback;
  return numberFromJson(j[key], where + "." + key);
}

long long integer(const Json& j, const std::string& where) {
  if (!j.is_number_integer()) fail(ErrorCategory::Input, "{}: expected an integer", where);
  return j.get<long long>();
}

long long integerOr(const Json& j, const char* key, long long fallback, const std::string& where) {
  if (!j.contains(key) || j[key].is_null()) return fallback;
  return integer(j[key], where + "." + key);
}

bool booleanOr(const Json& j, const char* key, bool fallback, const std::string& where) {
  if (!j.contains(key) || j[key].is_null()) return fallback;
  if (!j[key].is_boolean()) fail(ErrorCategory::Input, "{}.{}: expected true or false", where, key);
  return j[key].get<bool>();
}

std::string stringOr(const Json& j, const char* key, const std::string& fallback, const std::string& where) {
  if (!j.contains(key) || j[key].is_null()) return fallback;
  if (!j[key].is_string()) fail(ErrorCategory::Input, "{}.{}: expected a string", where, key);
  return j[key].get<std::string>();
}

Json latencyToJson(const LatencySummary& l) { return {{"p50", l.p50_ms}, {"p95", l.p95_ms}, {"max", l.max_ms}}; }

LatencySummary latencyFromJson(const Json& j, const std::string& where) {
  if (!j.is_object()) fail(ErrorCategory::Input, "{}: expected an object with p50/p95/max", where);
  LatencySummary l;
  l.p50_ms = numberOr(j, "p50", 0.0, where);
  l.p95_ms = numberOr(j, "p95", 0.0, where);
  l.max_ms = numberOr(j, "max", l.p95_ms, where);
  return l;
}

Json mapErrorToJson(const MapErrorSummary& e) {
  return {{"mean", e.mean_m}, {"std", e.std_m}, {"p95", e.p95_m}, {"coverage", e.coverage}, {"cells", e.cells}};
}

MapErrorSummary mapErrorFromJson(const Json& j, const std::string& where) {
  MapErrorSummary e;
  e.mean_m = numberFromJson(memberFromJson(j, "mean", where), where + ".mean");
  e.std_m = numberFromJson(memberFromJson(j, "std", where), where + ".std");
  e.p95_m = numberOr(j, "p95", 0.0, where);
  e.coverage = numberOr(j, "coverage", 0.0, where);
  const long long cells = integerOr(j, "cells", 0, where);
  if (cells < 0) fail(ErrorCategory::Input, "{}.cells: must not be negative", where);
  e.cells = static_cast<std::size_t>(cells);
  return e;
}

// Metric keys this module reads into typed fields; everything else goes to `extra`.
const char* const kMetricKeys[] = {"course",       "perception",     "seed",          "completed",         "steps",
                                   "unsafe_steps", "stops",          "late_plans",    "distance_m",        "sim_time_s",
                                   "wall_time_s",  "mean_speed_mps", "latency_ms",    "stage_ms",          "map_error_m",
                                   "lidar_map_error_m", "state_drift_m", "camera_fov_deg"};

std::string readText(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    fail(ErrorCategory::Input, "'{}' does not exist or is not a regular file", file.string());
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(ErrorCategory::Io, "cannot open '{}'", file.string());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

Json footstepToJson(const Footstep& s) {
  return {{"side", std::string(toString(s.side))},
          {"position", toJson(s.position)},
          {"yaw_rad", s.yaw_rad},
          {"normal", toJson(s.normal)},
          {"region_id", s.region_id}};
}

Footstep footstepFromJson(const Json& j, const std::string& where) {
  Footstep s;
  const Json& side = memberFromJson(j, "side", where);
  if (!side.is_string()) fail(ErrorCategory::Input, "{}.side: expected \"left\" or \"right\"", where);
  try {
    s.side = sideFromString(side.get<std::string>());
  } catch (const Error& e) {
    fail(ErrorCategory::Input, "{}.side: {}", where, e.what());
  }
  s.position = vector3FromJson(memberFromJson(j, "position", where), where + ".position");
  s.yaw_rad = numberFromJson(memberFromJson(j, "yaw_rad", where), where + ".yaw_rad");
  if (j.contains("normal")) {
    s.normal = vector3FromJson(j["normal"], where + ".normal");
    if (s.normal.norm() < 1e-9) fail(ErrorCategory::Input, "{}.normal: zero vector", where);
    s.normal.normalize();
  }
  s.region_id = static_cast<int>(integerOr(j, "region_id", -1, where));
  return s;
}

Json metricsToJson(const RunMetrics& m) {
  Json j = m.extra.is_object() ? m.extra : Json::object();
  j["course"] = m.course;
  j["perception"] = m.perception;
  j["seed"] = m.seed;
  j["completed"] = m.completed;
  j["steps"] = m.steps;
  j["unsafe_steps"] = m.unsafe_steps;
  j["stops"] = m.stops;
  j["late_plans"] = m.late_plans;
  j["distance_m"] = m.distance_m;
  j["sim_time_s"] = m.sim_time_s;
  j["wall_time_s"] = m.wall_time_s;
  j["mean_speed_mps"] = m.mean_speed_mps;
  j["latency_ms"] = latencyToJson(m.latency_ms);
  Json stages = Json::object();
  for (const auto& [name, l] : m.stage_ms) stages[name] = latencyToJson(l);
  j["stage_ms"] = stages;
  j["map_error_m"] = m.map_error_m ? mapErrorToJson(*m.map_error_m) : Json(nullptr);
  j["lidar_map_error_m"] = m.lidar_map_error_m ? mapErrorToJson(*m.lidar_map_error_m) : Json(nullptr);
  j["state_drift_m"] = m.state_drift_m;
  j["camera_fov_deg"] = {m.camera_fov_x_deg, m.camera_fov_y_deg};
  return j;
}

RunMetrics metricsFromJson(const Json& j, const std::string& source) {
  if (!j.is_object()) fail(ErrorCategory::Input, "{}: expected a JSON object", source);
  RunMetrics m;
  m.course = stringOr(j, "course", "", source);
  m.perception = stringOr(j, "perception", "", source);
  m.seed = integerOr(j, "seed", 0, source);
  m.completed = booleanOr(j, "completed", false, source);
  auto count = [&](const char* key) {
    const long long v = integerOr(j, key, 0, source);
    if (v < 0) fail(ErrorCategory::Input, "{}.{}: must not be negative", source, key);
    return static_cast<int>(v);
  };
  m.steps = count("steps");
  m.unsafe_steps = count("unsafe_steps");
  m.stops = count("stops");
  m.late_plans = count("late_plans");
  m.distance_m = numberOr(j, "distance_m", 0.0, source);
  m.sim_time_s = numberOr(j, "sim_time_s", 0.0, source);
  m.wall_time_s = numberOr(j, "wall_time_s", 0.0, source);
  m.mean_speed_mps = numberOr(j, "mean_speed_mps", 0.0, source);
  if (j.contains("latency_ms") && !j["latency_ms"].is_null())
    m.latency_ms = latencyFromJson(j["latency_ms"], source + ".latency_ms");
  if (j.contains("stage_ms") && !j["stage_ms"].is_null()) {
    const Json& stages = j["stage_ms"];
    if (!stages.is_object()) fail(ErrorCategory::Input, "{}.stage_ms: expected an object of stages", source);
    for (const auto& [name, l] : stages.items()) m.stage_ms[name] = latencyFromJson(l, source + ".stage_ms." + name);
  }
  if (j.contains("map_error_m") && !j["map_error_m"].is_null())
    m.map_error_m = mapErrorFromJson(j["map_error_m"], source + ".map_error_m");
  if (j.contains("lidar_map_error_m") && !j["lidar_map_error_m"].is_null())
    m.lidar_map_error_m = mapErrorFromJson(j["lidar_map_error_m"], source + ".lidar_map_error_m");
  m.state_drift_m = numberOr(j, "state_drift_m", 0.0, source);
  if (j.contains("camera_fov_deg") && !j["camera_fov_deg"].is_null()) {
    const Eigen::Vector2d fov = vector2FromJson(j["camera_fov_deg"], source + ".camera_fov_deg");
    if (fov.minCoeff() <= 0.0 || fov.maxCoeff() >= 180.0)
      fail(ErrorCategory::Input, "{}.camera_fov_deg: angles must lie in (0, 180)", source);
    m.camera_fov_x_deg = fov.x();
    m.camera_fov_y_deg = fov.y();
  }
  m.extra = Json::object();
  for (const auto& [key, value] : j.items()) {
    bool known = false;
    for (const char* k : kMetricKeys) known = known || key == k;
    if (!known) m.extra[key] = value;
  }
  return m;
}

Json replanToJson(const ReplanRecord& r) {
  Json stance = Json::array();
  for (const auto& s : r.predicted_stance) stance.push_back(footstepToJson(s));
  Json steps = Json::array();
  for (const auto& s : r.plan.steps) steps.push_back(footstepToJson(s));
  Json stages = Json::object();
  for (const auto& [name, ms] : r.stage_ms) stages[name] = ms;
  return {{"index", r.index},
          {"time_s", r.time_s},
          {"swing_side", std::string(toString(r.swing_side))},
          {"predicted_stance", stance},
          {"goal", r.goal ? toJson(*r.goal) : Json(nullptr)},
          {"regions", regionsToJson(r.regions)},
          {"plan", {{"steps", steps}, {"cost", r.plan.cost}, {"optimal", r.plan.optimal}, {"solve_time_ms", r.plan.solve_time_ms}}},
          {"solver", {{"name", r.solver.solver}, {"status", r.solver.status}, {"nodes", r.solver.nodes}, {"gap", r.solver.gap}}},
          {"latency_ms", r.latency_ms},
          {"stage_ms", stages},
          {"accepted", r.accepted},
          {"late", r.late},
          {"vantage", r.vantage},
          {"used_footholds", r.used_footholds},
          {"T_world_camera", r.T_world_camera ? toJson(*r.T_world_camera) : Json(nullptr)}};
}

ReplanRecord replanFromJson(const Json& j, const std::string& source) {
  if (!j.is_object()) fail(ErrorCategory::Input, "{}: expected a JSON object", source);
  ReplanRecord r;
  r.index = static_cast<int>(integer(memberFromJson(j, "index", source), source + ".index"));
  r.time_s = numberFromJson(memberFromJson(j, "time_s", source), source + ".time_s");
  const std::string side = stringOr(j, "swing_side", "left", source);
  try {
    r.swing_side = sideFromString(side);
  } catch (const Error& e) {
    fail(ErrorCategory::Input, "{}.swing_side: {}", source, e.what());
  }
  if (j.contains("predicted_stance")) {
    const Json& stance = j["predicted_stance"];
    if (!stance.is_array()) fail(ErrorCategory::Input, "{}.predicted_stance: expected an array", source);
    for (std::size_t i = 0; i < stance.size(); ++i)
      r.predicted_stance.push_back(footstepFromJson(stance[i], fmt::format("{}.predicted_stance[{}]", source, i)));
  }
  if (j.contains("goal") && !j["goal"].is_null()) r.goal = vector3FromJson(j["goal"], source + ".goal");
  r.regions = regionsFromJson(memberFromJson(j, "regions", source), source + ".regions");
  const Json& plan = memberFromJson(j, "plan", source);
  const Json& steps = memberFromJson(plan, "steps", source + ".plan");
  if (!steps.is_array()) fail(ErrorCategory::Input, "{}.plan.steps: expected an array", source);
  for (std::size_t i = 0; i < steps.size(); ++i)
    r.plan.steps.push_back(footstepFromJson(steps[i], fmt::format("{}.plan.steps[{}]", source, i)));
  r.plan.cost = numberOr(plan, "cost", 0.0, source + ".plan");
  r.plan.optimal = booleanOr(plan, "optimal", false, source + ".plan");
  r.plan.solve_time_ms = numberOr(plan, "solve_time_ms", 0.0, source + ".plan");
  if (j.contains("solver") && !j["solver"].is_null()) {
    const Json& s = j["solver"];
    if (!s.is_object()) fail(ErrorCategory::Input, "{}.solver: expected an object", source);
    r.solver.solver = stringOr(s, "name", "", source + ".solver");
    r.solver.status = stringOr(s, "status", "", source + ".solver");
    r.solver.nodes = static_cast<int>(integerOr(s, "nodes", 0, source + ".solver"));
    r.solver.gap = numberOr(s, "gap", 0.0, source + ".solver");
  }
  r.latency_ms = numberOr(j, "latency_ms", 0.0, source);
  if (j.contains("stage_ms") && !j["stage_ms"].is_null()) {
    const Json& stages = j["stage_ms"];
    if (!stages.is_object()) fail(ErrorCategory::Input, "{}.stage_ms: expected an object", source);
    for (const auto& [name, ms] : stages.items()) r.stage_ms[name] = numberFromJson(ms, source + ".stage_ms." + name);
  }
  r.accepted = booleanOr(j, "accepted", false, source);
  r.late = booleanOr(j, "late", false, source);
  r.vantage = booleanOr(j, "vantage", false, source);
  r.used_footholds = booleanOr(j, "used_footholds", false, source);
  if (j.contains("T_world_camera") && !j["T_world_camera"].is_null())
    r.T_world_camera = poseFromJson(j["T_world_camera"], source + ".T_world_camera");
  return r;
}

Json footstepsToJson(const std::vector<ExecutedStep>& steps) {
  Json list = Json::array();
  for (const auto& s : steps) {
    Json j = footstepToJson(s.step);
    j["index"] = s.index;
    j["time_s"] = s.time_s;
    j["plan_index"] = s.plan_index;
    if (s.commanded) j["commanded"] = footstepToJson(*s.commanded);
    j["safety"] = {{"supported_fraction", s.safety.supported_fraction},
                   {"height_error_m", s.safety.height_error_m},
                   {"normal_error_deg", s.safety.normal_error_deg},
                   {"safe", s.safety.safe}};
    list.push_back(std::move(j));
  }
  // The steps are where the feet landed (world); each one's "commanded" is in the humanoid frame.
  return {{"format", kFootstepsFormat}, {"version", kFootstepsVersion}, {"frame", "world"}, {"steps", list}};
}

std::vector<ExecutedStep> footstepsFromJson(const Json& j, const std::string& source) {
  if (!j.is_object() || j.value("format", "") != kFootstepsFormat)
    fail(ErrorCategory::Input, "{}: not a footfall footsteps file (expected \"format\": \"{}\")", source, kFootstepsFormat);
  if (j.value("version", 0) != kFootstepsVersion)
    fail(ErrorCategory::Input, "{}: footsteps format version {} is not supported", source, j.value("version", 0));
  const Json& list = memberFromJson(j, "steps", source);
  if (!list.is_array()) fail(ErrorCategory::Input, "{}: 'steps' must be an array", source);
  std::vector<ExecutedStep> steps;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string where = fmt::format("{}: steps[{}]", source, i);
    ExecutedStep s;
    s.step = footstepFromJson(list[i], where);
    s.index = static_cast<int>(integerOr(list[i], "index", static_cast<long long>(i), where));
    s.time_s = numberOr(list[i], "time_s", 0.0, where);
    s.plan_index = static_cast<int>(integerOr(list[i], "plan_index", -1, where));
    if (list[i].contains("commanded") && !list[i]["commanded"].is_null())
      s.commanded = footstepFromJson(list[i]["commanded"], where + ".commanded");
    if (list[i].contains("safety")) {
      const Json& safety = list[i]["safety"];
      const std::string sw = where + ".safety";
      if (!safety.is_object()) fail(ErrorCategory::Input, "{}: expected an object", sw);
      s.safety.supported_fraction = numberOr(safety, "supported_fraction", 1.0, sw);
      if (s.safety.supported_fraction < 0.0 || s.safety.supported_fraction > 1.0 + 1e-9)
        fail(ErrorCategory::Input, "{}.supported_fraction: {} is outside [0, 1]", sw, s.safety.supported_fraction);
      s.safety.height_error_m = numberOr(safety, "height_error_m", 0.0, sw);
      s.safety.normal_error_deg = numberOr(safety, "normal_error_deg", 0.0, sw);
      s.safety.safe = booleanOr(safety, "safe", true, sw);
    }
    steps.push_back(std::move(s));
  }
  return steps;
}

void writeMetrics(const std::filesystem::path& file, const RunMetrics& metrics) { writeJsonFile(file, metricsToJson(metrics)); }

RunMetrics readMetrics(const std::filesystem::path& file) { return metricsFromJson(readJsonFile(file), file.string()); }

void writePlans(const std::filesystem::path& file, const std::vector<ReplanRecord>& replans) {
  std::string text;
  for (const auto& r : replans) text += replanToJson(r).dump() + "\n";
  writeTextFileAtomic(file, text);
}

std::vector<ReplanRecord> readPlans(const std::filesystem::path& file) {
  std::istringstream in(readText(file));
  std::vector<ReplanRecord> replans;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = fmt::format("{}:{}", file.string(), line_no);
    Json j;
    try {
      j = Json::parse(line);
    } catch (const Json::parse_error& e) {
      fail(ErrorCategory::Input, "{}: malformed JSON at column {}", where, e.byte);
    }
    replans.push_back(replanFromJson(j, where));
  }
  return replans;
}

void writeFootsteps(const std::filesystem::path& file, const std::vector<ExecutedStep>& steps) {
  writeJsonFile(file, footstepsToJson(steps));
}

std::vector<ExecutedStep> readFootsteps(const std::filesystem::path& file) {
  return footstepsFromJson(readJsonFile(file), file.string());
}

void writeTrajectory(const std::filesystem::path& file, const std::vector<TrajectorySample>& samples) {
  std::string text = "# timestamp_s tx ty tz qx qy qz qw\n";
  for (const auto& s : samples) {
    const Eigen::Quaterniond q(s.T_world_body.linear());
    const Eigen::Vector3d t = s.T_world_body.translation();
    text += fmt::format("{:.6f} {:.6f} {:.6f} {:.6f} {:.9f} {:.9f} {:.9f} {:.9f}\n", s.time_s, t.x(), t.y(), t.z(), q.x(),
                        q.y(), q.z(), q.w());
  }
  writeTextFileAtomic(file, text);
}

std::vector<TrajectorySample> readTrajectory(const std::filesystem::path& file) {
  std::istringstream in(readText(file));
  std::vector<TrajectorySample> samples;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    double v[8];
    int n = 0;
    std::string token;
    while (fields >> token) {
      if (n == 8) fail(ErrorCategory::Input, "{}:{}: more than 8 values (expected t tx ty tz qx qy qz qw)", file.string(), line_no);
      char* end = nullptr;
      v[n] = std::strtod(token.c_str(), &end);
      if (end == token.c_str() || *end != '\0')
        fail(ErrorCategory::Input, "{}:{}: '{}' is not a number", file.string(), line_no, token);
      if (!std::isfinite(v[n])) fail(ErrorCategory::Input, "{}:{}: value {} is not finite", file.string(), line_no, n + 1);
      ++n;
    }
    if (n != 8) fail(ErrorCategory::Input, "{}:{}: expected 8 values (t tx ty tz qx qy qz qw), got {}", file.string(), line_no, n);
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (q.norm() < 1e-9) fail(ErrorCategory::Input, "{}:{}: zero quaternion", file.string(), line_no);
    q.normalize();
    TrajectorySample s;
    s.time_s = v[0];
    s.T_world_body = Eigen::Isometry3d::Identity();
    s.T_world_body.linear() = q.toRotationMatrix();
    s.T_world_body.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    if (!samples.empty() && s.time_s < samples.back().time_s)
      fail(ErrorCategory::Input, "{}:{}: time {} goes backwards (previous {})", file.string(), line_no, s.time_s,
           samples.back().time_s);
    samples.push_back(s);
  }
  return samples;
}

void writeRunRecord(const std::filesystem::path& dir, const RunRecord& record) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) fail(ErrorCategory::Io, "cannot create output folder '{}': {}", dir.string(), ec.message());
  writeHeightmap(dir / kHeightmapFile, record.heightmap);
  if (record.ground_truth) writeHeightmap(dir / kGroundTruthHeightmapFile, *record.ground_truth);
  if (record.lidar) writeHeightmap(dir / kLidarHeightmapFile, *record.lidar);
  writeRegions(dir / kRegionsFile, record.regions);
  writePlans(dir / kPlansFile, record.replans);
  writeFootsteps(dir / kFootstepsFile, record.steps);
  writeTrajectory(dir / kTrajectoryFile, record.trajectory);
  if (!record.camera_trajectory.empty()) writeTrajectory(dir / kCameraTrajectoryFile, record.camera_trajectory);
  // Last, so that a folder with metrics.json is a complete record.
  writeMetrics(dir / kMetricsFile, record.metrics);
}

RunRecord readRunRecord(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) fail(ErrorCategory::Input, "run folder '{}' does not exist", dir.string());
  if (!std::filesystem::exists(dir / kMetricsFile, ec))
    fail(ErrorCategory::Input, "'{}' is not a run folder: it has no {}", dir.string(), kMetricsFile);
  RunRecord r;
  r.metrics = readMetrics(dir / kMetricsFile);
  r.heightmap = readHeightmap(dir / kHeightmapFile);
  if (std::filesystem::exists(dir / kGroundTruthHeightmapFile, ec)) r.ground_truth = readHeightmap(dir / kGroundTruthHeightmapFile);
  if (std::filesystem::exists(dir / kLidarHeightmapFile, ec)) r.lidar = readHeightmap(dir / kLidarHeightmapFile);
  r.regions = readRegions(dir / kRegionsFile);
  if (std::filesystem::exists(dir / kPlansFile, ec)) r.replans = readPlans(dir / kPlansFile);
  if (std::filesystem::exists(dir / kFootstepsFile, ec)) r.steps = readFootsteps(dir / kFootstepsFile);
  if (std::filesystem::exists(dir / kTrajectoryFile, ec)) r.trajectory = readTrajectory(dir / kTrajectoryFile);
  if (std::filesystem::exists(dir / kCameraTrajectoryFile, ec)) r.camera_trajectory = readTrajectory(dir / kCameraTrajectoryFile);
  return r;
}

}  // namespace footfall::io
