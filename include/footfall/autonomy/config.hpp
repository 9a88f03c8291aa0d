#pragma once

#include "footfall/core/config.hpp"

namespace footfall::autonomy {

/// The continuous walking loop (paper Sect. II-A, Algorithm 1).
struct AutonomyConfig {
  /// Footsteps per plan. Replanning happens at every liftoff, so only the first two steps of a
  /// plan are ever executed before the next plan replaces it; 4 keeps a look-ahead of two strides
  /// at a fraction of the branch-and-bound cost of 8 (uneven-gaps with ground-truth maps:
  /// 4 steps completes with a median planning time of ~45 ms, 8 steps runs into the time limit).
  int plan_steps = 4;
  /// Footsteps per plan at least (up to plan_steps). With 1 the planner may take a single step
  /// that leaves the other foot no region within reach (random course, seed 11: the right foot
  /// stepped onto the next row, the left then had nowhere to go); 2 keeps a step of look-ahead.
  int plan_min_steps = 2;
  double goal_beyond_farthest_region_m = 1.0;///< navigation goal distance past the farthest region
  double heading_rad = 0.0;                  ///< direction of travel (course heading) in the humanoid frame
  double region_ahead_margin_m = 0.10;       ///< a region counts as "ahead" if it reaches this far past the leading foot
  double goal_tolerance_m = 0.15;            ///< halt when the stance midpoint is this close to a user goal
  double max_sim_time_s = 600.0;             ///< give up after this much simulated time
  int max_steps = 200;                       ///< give up after this many executed steps
  int max_consecutive_failed_plans = 3;      ///< halt (stuck) after this many failed replans while standing
  double max_wait_for_map_s = 5.0;           ///< halt if standing this long without any region in view
  /// Halt (stuck) when the stance midpoint has not advanced min_progress_m (along the heading, or
  /// towards a user goal) in this many executed steps: at a dead end the planner's best plan is
  /// a step in place, which would otherwise repeat until max_steps. Long enough (35 s at the
  /// Atlas gait) for a LIDAR map to fill in while the robot marks time. 0 disables.
  int max_steps_without_progress = 25;
  double min_progress_m = 0.10;
  /// When a plan fails on the regions, the planner is asked once more with a foothold region at
  /// each foot of the (predicted) stance (addStanceFootholds): a gap in the map under the feet
  /// then no longer leaves it without a first step, and the robot marks time (and backs away,
  /// below) instead of halting. Not used otherwise: a foothold repeats a placement, good or bad.
  bool stance_footholds = true;
  /// A planned step that puts the standing foot back onto its own spot (its contact patch
  /// within this of the current one: marking time, a small shuffle) takes the plane that foot
  /// stands on, from the state estimate, instead of the map's region plane (onStanceContact).
  /// 0 = off, the default: at 0.03 random 19's marking time had 5 unsafe steps instead of 7, but
  /// the uniform-blocks stereo walk then ended at its last row's dead end
  /// (docs/results/walking.md, 2026-12-21).
  double stance_contact_margin_m = 0.0;
  /// A dead end is often ground the robot cannot see from where it stands: below the camera's
  /// field of view or behind its own legs, right ahead of the toes. After this many executed steps
  /// without progress the robot backs away by vantage_backoff_m (a plan towards a goal behind the
  /// stance, still only on regions) so that the camera sees that ground from farther away, then
  /// walks on; at most max_vantage_backoffs times per dead end, all within the one
  /// max_steps_without_progress allowance (marking time lets the state estimate drift under the
  /// feet: on uneven-gaps, two back-offs with a fresh allowance after each put 12 steps more than
  /// 2 cm off the true height at the last row). The robot also backs away, once, when
  /// max_consecutive_failed_plans plans fail while it stands after having walked. 0 disables both.
  int vantage_after_steps = 6;
  double vantage_backoff_m = 0.35;
  int max_vantage_backoffs = 1;
  bool realtime = false;                     ///< run against the wall clock instead of the simulated clock
  /// With `realtime`, the perception thread (and the workers it starts) runs this many nice
  /// steps below the planning thread: a replanning must be ready before touchdown, while a frame
  /// that waits a few tens of milliseconds only arrives later. 0 = the same priority.
  int realtime_perception_nice = 10;
  /// On the simulated clock, whether the simulated perception (rendering the pair, stereo,
  /// fusion, as fast as the cores allow) keeps running while a replanning runs. Off, the
  /// replanning runs alone and perception catches up after it: no result changes (the
  /// replanning's map is taken at liftoff), and latency_ms measures the replanning itself rather
  /// than the simulator's renderer competing with it for the cores (which tripled the median on
  /// 2 cores). With `realtime` both always run at once, as on a robot.
  bool perception_while_planning = false;
  /// The robot's own legs hide the ground around its feet from the head camera. At the start
  /// nothing has been seen there yet, so the perception pipelines take the unobserved cells within
  /// this distance of the start feet to lie on the plane of those feet (the robot stands on it);
  /// once walking, that ground was seen on the way. 0 disables.
  double start_ground_prior_radius_m = 0.5;
  /// Segmentation runs on the part of the snapshot the plan can reach: from this far behind the
  /// stance midpoint to plan_reach_m ahead of it along the heading, and segment_half_width_m to
  /// either side. Half the cost of the whole fusion window, and the floor far beside the course
  /// no longer competes with the ground in front of the feet for a segment's regions.
  double segment_behind_m = 0.5;
  double segment_half_width_m = 1.0;
  /// The planner sees only regions within this distance of the stance midpoint (a plan of
  /// plan_steps steps of at most ~0.35 m cannot use anything farther) ...
  double plan_reach_m = 2.5;
  /// ... and whose yaw interval comes within this of the heading (a region offered only for a
  /// foot turned across the course cannot be used by a plan that walks along it).
  double plan_yaw_window_rad = 0.7853981633974483;  // pi/4
  /// Branch-and-bound nodes per replanning at most (the smaller of this and
  /// planning.search.max_nodes): the best certified-feasible plan found by then is used. A node
  /// budget, unlike a time limit, bounds the latency without making a walk on the simulated clock
  /// depend on the machine's load. Most replannings need under 400 nodes; one uneven-gaps plan
  /// took 15241 nodes (342 ms) to certify a plan no better than the one it had found early.
  int plan_max_nodes = 3000;

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

}  // namespace footfall::autonomy
