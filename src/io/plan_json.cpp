#include "footfall/io/plan_json.hpp"

#include <cmath>

#include "footfall/core/error.hpp"

namespace footfall::io {

Json planToJson(const FootstepPlan& plan, const Json& solver) {
  Json steps = Json::array();
  for (const auto& s : plan.steps) {
    const Eigen::Isometry3d T = s.pose();
    steps.push_back({{"side", std::string(toString(s.side))},
                     {"position", toJson(s.position)},
                     {"yaw_rad", s.yaw_rad},
                     {"normal", toJson(s.normal)},
                     {"region_id", s.region_id},
                     {"pose", toJson(T)}});
  }
  return {{"format", "footfall-plan"},
          {"version", 1},
          {"cost", std::isfinite(plan.cost) ? Json(plan.cost) : Json(nullptr)},
          {"optimal", plan.optimal},
          {"solve_time_ms", plan.solve_time_ms},
          {"solver", solver},
          {"steps", steps}};
}

FootstepPlan planFromJson(const Json& j, const std::string& source) {
  if (!j.is_object()) fail(ErrorCategory::Input, "{}: expected a JSON object", source);
  if (j.value("format", std::string()) != "footfall-plan")
    fail(ErrorCategory::Input, "{}: format must be \"footfall-plan\"", source);
  if (!j.contains("version") || !j["version"].is_number_integer() || j["version"].get<int>() != 1)
    fail(ErrorCategory::Input, "{}: unsupported version (expected 1)", source);
  if (!j.contains("steps") || !j["steps"].is_array()) fail(ErrorCategory::Input, "{}: steps must be an array", source);
  FootstepPlan plan;
  if (j.contains("cost") && j["cost"].is_number()) plan.cost = j["cost"].get<double>();
  if (j.contains("optimal") && j["optimal"].is_boolean()) plan.optimal = j["optimal"].get<bool>();
  if (j.contains("solve_time_ms") && j["solve_time_ms"].is_number()) plan.solve_time_ms = j["solve_time_ms"].get<double>();
  const Json& steps = j["steps"];
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const std::string what = fmt::format("{}: steps[{}]", source, i);
    const Json& s = steps[i];
    if (!s.is_object()) fail(ErrorCategory::Input, "{}: expected an object", what);
    Footstep f;
    if (!s.contains("side") || !s["side"].is_string()) fail(ErrorCategory::Input, "{}.side: expected \"left\" or \"right\"", what);
    f.side = sideFromString(s["side"].get<std::string>());
    if (!s.contains("position")) fail(ErrorCategory::Input, "{}.position is missing", what);
    f.position = vector3FromJson(s["position"], what + ".position");
    if (!s.contains("yaw_rad") || !s["yaw_rad"].is_number() || !std::isfinite(s["yaw_rad"].get<double>()))
      fail(ErrorCategory::Input, "{}.yaw_rad: expected a finite number", what);
    f.yaw_rad = s["yaw_rad"].get<double>();
    if (s.contains("normal")) f.normal = vector3FromJson(s["normal"], what + ".normal");
    if (s.contains("region_id")) {
      if (!s["region_id"].is_number_integer()) fail(ErrorCategory::Input, "{}.region_id: expected an integer", what);
      f.region_id = s["region_id"].get<int>();
    }
    plan.steps.push_back(f);
  }
  return plan;
}

void writePlan(const std::filesystem::path& file, const FootstepPlan& plan, const Json& solver) {
  writeJsonFile(file, planToJson(plan, solver));
}

FootstepPlan readPlan(const std::filesystem::path& file) { return planFromJson(readJsonFile(file), file.string()); }

}  // namespace footfall::io
