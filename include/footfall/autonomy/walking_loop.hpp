#pragma once
// The continuous walking loop (paper Algorithm 1). At every foot liftoff it predicts the stance
// at the next double support, snapshots the map, segments it, picks the navigation goal, plans,
// validates and — if the plan is valid and on time — replaces the queued steps (never the step
// in swing). Perception runs on its own thread throughout.
//
// Clock: by default simulated time drives everything and results are deterministic: the map
// snapshot at a liftoff contains exactly the frames up to that liftoff, and planning is treated
// as finishing before touchdown (its wall time is still measured, with the simulated perception
// paused meanwhile unless `perception_while_planning`). With `realtime`, simulated
// time follows the wall clock, perception consumes frames as wall time reaches them, and a plan
// that is not ready when the swing foot lands is dropped and counted as late.

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "footfall/autonomy/config.hpp"
#include "footfall/autonomy/interfaces.hpp"
#include "footfall/core/profiler.hpp"
#include "footfall/core/robot.hpp"

namespace footfall::autonomy {

struct ReplanEvent {
  double time_s = 0.0;          ///< simulated time of the liftoff (or of standing) that triggered it
  int executed_steps = 0;       ///< steps completed before this replanning
  bool while_standing = false;  ///< planned with both feet down (start, or after a stop)
  Stance predicted_stance;
  Side first_swing = Side::Left;
  std::shared_ptr<const RegionSet> regions;
  std::optional<Eigen::Vector3d> goal;
  PlanOutcome outcome;
  ValidationOutcome validation;
  bool accepted = false;        ///< the queue was replaced by this plan
  bool late = false;            ///< ready after touchdown (realtime only)
  bool end_of_course = false;   ///< no region ahead of the predicted stance, and no terrain seen there
  /// Terrain is seen ahead but no region there is steppable yet (e.g. fused cells still too few
  /// observations): not the end of the course; standing, the robot waits for it like for the map.
  bool waiting_for_terrain = false;
  /// Planned towards a vantage point behind the stance (backing away from a dead end).
  bool vantage = false;
  /// The plan failed on the regions alone and was asked again with the stance footholds.
  bool used_footholds = false;
  double latency_ms = 0.0;      ///< wall time from liftoff to validated plan
  std::map<std::string, double> stage_ms;  ///< segment, plan, validate (wall ms)
  /// The map window that was segmented; set only with WalkOptions::on_replan, and released
  /// after it (a walk's windows would not fit in memory together).
  std::shared_ptr<const Heightmap> segment_input;
};

struct WalkOptions {
  AutonomyConfig autonomy;
  GaitConfig gait;
  Side first_swing = Side::Left;
  std::optional<Eigen::Vector3d> user_goal;  ///< x, y, yaw; default: 1 m beyond the farthest region
  /// Called after every executed step (progress reporting), on the loop's thread.
  std::function<void(const StepOutcome&, int executed_steps)> on_step;
  /// Optional finish line, asked at every double support: true ends the walk as reached (the
  /// simulator's course end, judged on the true feet). Without it, a course whose floor goes on
  /// past its end would be walked until a limit.
  std::function<bool()> finished;
  /// Optional: called on the loop's thread with every replanning as it is recorded, its
  /// segment_input set (e.g. to save the maps the planner saw).
  std::function<void(const ReplanEvent&)> on_replan;
};

struct WalkResult {
  std::vector<StepOutcome> steps;
  std::vector<ReplanEvent> replans;
  int stops = 0;         ///< times the robot stood still waiting for a plan
  int late_plans = 0;
  int rejected_plans = 0;///< failed or invalid plans (the queue was kept)
  int vantage_backoffs = 0;  ///< times the robot backed away from a dead end to look again
  int unsafe_steps = 0;
  bool fell = false;
  bool reached_end = false;  ///< halted because no region lay ahead or the user goal was reached
  std::string halt_reason;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  std::vector<double> latency_ms;  ///< per liftoff replanning
  /// Stages: snapshot, segment, plan, validate, replan (shared so results stay copyable).
  std::shared_ptr<Profiler> profiler = std::make_shared<Profiler>();
  std::shared_ptr<const Heightmap> final_map;
  std::shared_ptr<const RegionSet> final_regions;
};

/// Runs until the course ends, the user goal is reached, the robot falls, gets stuck, or a limit
/// in `options.autonomy` is hit. Throws Error(Config) for invalid options; errors thrown by the
/// stages propagate after the perception thread has been stopped.
WalkResult runWalkingLoop(Robot& robot, Perception& perception, const LoopStages& stages, const WalkOptions& options);

}  // namespace footfall::autonomy
