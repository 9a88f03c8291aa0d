#pragma once
// plan.json: a footstep plan handed from planning to autonomy and the simulator (docs/formats.md).

#include <filesystem>

#include "footfall/core/footstep.hpp"
#include "footfall/core/json.hpp"

namespace footfall::io {

/// `solver` (any JSON object, e.g. status, gap, nodes) is stored under "solver" as is.
Json planToJson(const FootstepPlan& plan, const Json& solver = Json::object());
/// Throws Error(Input) naming the JSON path of the first bad value (e.g. "steps[2].position").
FootstepPlan planFromJson(const Json& j, const std::string& source = "plan.json");

void writePlan(const std::filesystem::path& file, const FootstepPlan& plan, const Json& solver = Json::object());
FootstepPlan readPlan(const std::filesystem::path& file);

}  // namespace footfall::io
