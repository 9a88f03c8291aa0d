#include "footfall/planning/config.hpp"

#include <cmath>

#include "footfall/core/error.hpp"

namespace footfall::planning {

void PlanningCostConfig::visitFields(ConfigVisitor& v) {
  v.field("step_axis_weights", step_axis_weights, "weights [x, y, z, yaw] of the displacement from the nominal stance");
  v.field("goal_yaw_weight", goal_yaw_weight, "yaw weight relative to position in the goal cost");
  v.field("rotation_regularisation", rotation_regularisation, "weight on cos^2+sin^2 auxiliaries (strict convexity)");
}

void PlanningCostConfig::validate() const {
  if (step_axis_weights.size() != 4)
    fail(ErrorCategory::Config, "planning.cost.step_axis_weights must have 4 entries [x, y, z, yaw], got {}",
         step_axis_weights.size());
  for (double w : step_axis_weights)
    if (!(w > 0) || !std::isfinite(w)) fail(ErrorCategory::Config, "planning.cost.step_axis_weights must be positive and finite");
  if (!(goal_yaw_weight >= 0) || !std::isfinite(goal_yaw_weight))
    fail(ErrorCategory::Config, "planning.cost.goal_yaw_weight must be >= 0");
  if (!(rotation_regularisation > 0 && rotation_regularisation <= 1))
    fail(ErrorCategory::Config, "planning.cost.rotation_regularisation must be in (0, 1]");
}

void PlanningModelConfig::visitFields(ConfigVisitor& v) {
  v.field("polygon_sides", polygon_sides, "sides of the polygon inscribed in each reachability circle");
  v.field("yaw_padding_rad", yaw_padding_rad, "rotation domain: start/goal yaw span widened by this");
  v.field("region_tolerance_m", region_tolerance_m, "validation slack for region and reachability rows");
}

void PlanningModelConfig::validate() const {
  if (polygon_sides < 4 || polygon_sides > 64)
    fail(ErrorCategory::Config, "planning.model.polygon_sides must be in [4, 64], got {}", polygon_sides);
  if (!(yaw_padding_rad >= 0 && yaw_padding_rad <= 3.2))
    fail(ErrorCategory::Config, "planning.model.yaw_padding_rad must be in [0, pi]");
  if (!(region_tolerance_m > 0 && region_tolerance_m < 0.01))
    fail(ErrorCategory::Config, "planning.model.region_tolerance_m must be in (0, 0.01)");
}

void PlanningSearchConfig::visitFields(ConfigVisitor& v) {
  v.field("max_nodes", max_nodes, "branch-and-bound node limit");
  v.field("dive", dive, "round relaxed solutions into incumbents");
  v.field("warm_start", warm_start, "seed the search with the previous plan shifted by one step");
}

void PlanningSearchConfig::validate() const {
  if (max_nodes < 1) fail(ErrorCategory::Config, "planning.search.max_nodes must be >= 1");
}

void PlanningAstarConfig::visitFields(ConfigVisitor& v) {
  v.field("forward_samples", forward_samples, "lattice forward offsets");
  v.field("lateral_samples", lateral_samples, "lattice step widths");
  v.field("yaw_samples", yaw_samples, "lattice yaw changes");
  v.field("max_expansions", max_expansions, "A* expansion limit");
}

void PlanningAstarConfig::validate() const {
  if (forward_samples < 2 || lateral_samples < 1 || yaw_samples < 1)
    fail(ErrorCategory::Config, "planning.astar: need forward_samples >= 2, lateral_samples >= 1, yaw_samples >= 1");
  if (max_expansions < 1) fail(ErrorCategory::Config, "planning.astar.max_expansions must be >= 1");
}

void PlanningConfig::visitFields(ConfigVisitor& v) {
  v.choice("solver", solver, {"native", "bonmin", "cbc", "astar"}, "footstep solver backend");
  v.field("rotation_segments", rotation_segments, "piecewise-linear segments for sin/cos of yaw");
  v.field("goal_weight", goal_weight, "weight of the terminal goal cost");
  v.field("step_weight", step_weight, "weight of the displacement from the nominal step");
  v.field("trim_cost", trim_cost, "cost per footstep taken");
  v.field("time_limit_s", time_limit_s, "solver time limit");
  v.field("mip_gap", mip_gap, "relative optimality gap for termination");
  v.choice("bonmin_algorithm", bonmin_algorithm, {"B-OA", "B-BB", "B-QG", "B-Hyb"},
           "Bonmin algorithm of the bonmin oracle (B-OA: outer-approximation decomposition)");
  v.field("astar_fallback", astar_fallback, "run the lattice A* when the MIQP finds no plan in time");
  v.section("cost", cost, "objective weights");
  v.section("model", model, "reachability and rotation approximations");
  v.section("search", search, "branch-and-bound");
  v.section("astar", astar, "lattice A* planner");
}

void PlanningConfig::validate() const {
  if (rotation_segments < 1 || rotation_segments > 64)
    fail(ErrorCategory::Config, "planning.rotation_segments must be in [1, 64], got {}", rotation_segments);
  if (!(goal_weight > 0)) fail(ErrorCategory::Config, "planning.goal_weight must be positive");
  if (!(step_weight > 0)) fail(ErrorCategory::Config, "planning.step_weight must be positive");
  if (!(trim_cost >= 0)) fail(ErrorCategory::Config, "planning.trim_cost must be >= 0");
  if (!(time_limit_s > 0)) fail(ErrorCategory::Config, "planning.time_limit_s must be positive");
  if (!(mip_gap >= 0 && mip_gap < 1)) fail(ErrorCategory::Config, "planning.mip_gap must be in [0, 1)");
  cost.validate();
  model.validate();
  search.validate();
  astar.validate();
}

}  // namespace footfall::planning
