#include "footfall/planning/config.hpp"

#include "footfall/core/error.hpp"

namespace footfall::planning {

void PlanningConfig::visitFields(ConfigVisitor& v) {
  v.choice("solver", solver, {"native", "bonmin", "cbc"}, "mixed-integer solver backend");
  v.field("rotation_segments", rotation_segments, "piecewise-linear segments for sin/cos of yaw");
  v.field("goal_weight", goal_weight, "weight of the terminal goal cost");
  v.field("step_weight", step_weight, "weight of the displacement from the nominal step");
  v.field("trim_cost", trim_cost, "cost per footstep taken");
  v.field("time_limit_s", time_limit_s, "solver time limit");
  v.field("mip_gap", mip_gap, "relative optimality gap for termination");
}

void PlanningConfig::validate() const {
  if (rotation_segments < 1 || rotation_segments > 64)
    fail(ErrorCategory::Config, "planning.rotation_segments must be in [1, 64], got {}", rotation_segments);
  if (!(goal_weight > 0)) fail(ErrorCategory::Config, "planning.goal_weight must be positive");
  if (!(step_weight >= 0)) fail(ErrorCategory::Config, "planning.step_weight must be >= 0");
  if (!(trim_cost >= 0)) fail(ErrorCategory::Config, "planning.trim_cost must be >= 0");
  if (!(time_limit_s > 0)) fail(ErrorCategory::Config, "planning.time_limit_s must be positive");
  if (!(mip_gap >= 0 && mip_gap < 1)) fail(ErrorCategory::Config, "planning.mip_gap must be in [0, 1)");
}

}  // namespace footfall::planning
