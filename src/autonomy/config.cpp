#include "footfall/autonomy/config.hpp"

#include <cmath>

#include "footfall/core/error.hpp"

namespace footfall::autonomy {

void AutonomyConfig::visitFields(ConfigVisitor& v) {
  v.field("plan_steps", plan_steps, "footsteps per plan");
  v.field("plan_min_steps", plan_min_steps, "footsteps per plan at least (2: the step after the next one must exist)");
  v.field("goal_beyond_farthest_region_m", goal_beyond_farthest_region_m, "navigation goal past the farthest region");
  v.field("heading_rad", heading_rad, "direction of travel in the humanoid frame");
  v.field("region_ahead_margin_m", region_ahead_margin_m, "a region is ahead if it reaches this far past the leading foot");
  v.field("goal_tolerance_m", goal_tolerance_m, "halt this close to a user goal");
  v.field("max_sim_time_s", max_sim_time_s, "simulated time limit of a walk");
  v.field("max_steps", max_steps, "executed step limit of a walk");
  v.field("max_consecutive_failed_plans", max_consecutive_failed_plans, "failed replans while standing before giving up");
  v.field("max_wait_for_map_s", max_wait_for_map_s, "standing time without any region before giving up");
  v.field("max_steps_without_progress", max_steps_without_progress, "executed steps without min_progress_m of progress before giving up (0: never)");
  v.field("min_progress_m", min_progress_m, "progress along the heading (or towards a user goal) that counts");
  v.field("stance_footholds", stance_footholds, "when a plan fails, plan again with a foothold region at each stance foot");
  v.field("stance_contact_margin_m", stance_contact_margin_m,
          "a step within this of the standing foot's own contact patch takes that contact's plane (0 = off)");
  v.field("vantage_after_steps", vantage_after_steps, "steps without progress (or failed plans while standing) before backing away to look again (0: never)");
  v.field("vantage_backoff_m", vantage_backoff_m, "how far to back away from a dead end");
  v.field("max_vantage_backoffs", max_vantage_backoffs, "back-offs per dead end");
  v.field("realtime", realtime, "wall-clock perception and planning instead of the simulated clock");
  v.field("realtime_perception_nice", realtime_perception_nice,
          "realtime: the perception thread runs this many nice steps below the planner (0: same priority)");
  v.field("perception_while_planning", perception_while_planning,
          "simulated clock: keep the simulated perception running while a replanning runs (off: the replanning runs alone; results are the same)");
  v.field("start_ground_prior_radius_m", start_ground_prior_radius_m, "unobserved ground this close to the start feet is their plane");
  v.field("segment_behind_m", segment_behind_m, "segmentation window starts this far behind the stance");
  v.field("segment_half_width_m", segment_half_width_m, "segmentation window half width across the heading");
  v.field("plan_reach_m", plan_reach_m, "the planner sees regions within this distance of the stance");
  v.field("plan_yaw_window_rad", plan_yaw_window_rad, "... whose yaw interval comes this close to the heading");
  v.field("plan_max_nodes", plan_max_nodes, "branch-and-bound nodes per replanning at most (with planning.search.max_nodes)");
}

void AutonomyConfig::validate() const {
  if (plan_steps < 1 || plan_steps > 40) fail(ErrorCategory::Config, "autonomy.plan_steps must be in [1, 40], got {}", plan_steps);
  if (plan_min_steps < 1 || plan_min_steps > plan_steps)
    fail(ErrorCategory::Config, "autonomy.plan_min_steps must be in [1, plan_steps = {}], got {}", plan_steps, plan_min_steps);
  if (!(goal_beyond_farthest_region_m >= 0)) fail(ErrorCategory::Config, "autonomy.goal_beyond_farthest_region_m must be >= 0");
  if (!std::isfinite(heading_rad)) fail(ErrorCategory::Config, "autonomy.heading_rad must be finite");
  if (!(region_ahead_margin_m >= 0)) fail(ErrorCategory::Config, "autonomy.region_ahead_margin_m must be >= 0");
  if (!(stance_contact_margin_m >= 0 && stance_contact_margin_m <= 0.2))
    fail(ErrorCategory::Config, "autonomy.stance_contact_margin_m must be in [0, 0.2] m, got {}", stance_contact_margin_m);
  if (!(goal_tolerance_m > 0)) fail(ErrorCategory::Config, "autonomy.goal_tolerance_m must be positive");
  if (!(max_sim_time_s > 0)) fail(ErrorCategory::Config, "autonomy.max_sim_time_s must be positive");
  if (realtime_perception_nice < 0 || realtime_perception_nice > 19)
    fail(ErrorCategory::Config, "autonomy.realtime_perception_nice must be in [0, 19], got {}", realtime_perception_nice);
  if (max_steps < 1) fail(ErrorCategory::Config, "autonomy.max_steps must be >= 1");
  if (!(max_wait_for_map_s > 0)) fail(ErrorCategory::Config, "autonomy.max_wait_for_map_s must be positive");
  if (!(start_ground_prior_radius_m >= 0 && start_ground_prior_radius_m <= 2.0))
    fail(ErrorCategory::Config, "autonomy.start_ground_prior_radius_m must be in [0, 2], got {}", start_ground_prior_radius_m);
  if (!(segment_behind_m >= 0)) fail(ErrorCategory::Config, "autonomy.segment_behind_m must be >= 0, got {}", segment_behind_m);
  if (!(segment_half_width_m > 0))
    fail(ErrorCategory::Config, "autonomy.segment_half_width_m must be positive, got {}", segment_half_width_m);
  if (!(plan_reach_m > 0)) fail(ErrorCategory::Config, "autonomy.plan_reach_m must be positive, got {}", plan_reach_m);
  if (!(plan_yaw_window_rad >= 0)) fail(ErrorCategory::Config, "autonomy.plan_yaw_window_rad must be >= 0, got {}", plan_yaw_window_rad);
  if (plan_max_nodes < 1) fail(ErrorCategory::Config, "autonomy.plan_max_nodes must be >= 1, got {}", plan_max_nodes);
  if (max_consecutive_failed_plans < 1) fail(ErrorCategory::Config, "autonomy.max_consecutive_failed_plans must be >= 1");
  if (max_steps_without_progress < 0) fail(ErrorCategory::Config, "autonomy.max_steps_without_progress must be >= 0");
  if (!(min_progress_m > 0)) fail(ErrorCategory::Config, "autonomy.min_progress_m must be positive, got {}", min_progress_m);
  if (vantage_after_steps < 0) fail(ErrorCategory::Config, "autonomy.vantage_after_steps must be >= 0, got {}", vantage_after_steps);
  if (!(vantage_backoff_m > 0 && vantage_backoff_m <= 2.0))
    fail(ErrorCategory::Config, "autonomy.vantage_backoff_m must be in (0, 2], got {}", vantage_backoff_m);
  if (max_vantage_backoffs < 0) fail(ErrorCategory::Config, "autonomy.max_vantage_backoffs must be >= 0, got {}", max_vantage_backoffs);
}

}  // namespace footfall::autonomy
