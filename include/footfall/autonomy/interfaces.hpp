#pragma once
// What the walking loop talks to. The loop (Algorithm 1) is independent of where the robot,
// its map and its planner come from: the simulator or a real robot drives `Robot`, a stereo,
// LIDAR or ground-truth pipeline drives `Perception`, and `LoopStages` binds segmentation,
// planning and validation.

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "footfall/core/footstep.hpp"
#include "footfall/core/heightmap.hpp"
#include "footfall/core/json.hpp"
#include "footfall/core/region.hpp"

namespace footfall::autonomy {

/// Where both feet are (state estimate, humanoid frame).
struct Stance {
  Footstep left;
  Footstep right;

  const Footstep& foot(Side s) const { return s == Side::Left ? left : right; }
  Footstep& foot(Side s) { return s == Side::Left ? left : right; }
  Eigen::Vector3d midpoint() const { return 0.5 * (left.position + right.position); }
};

/// Result of executing one step, as judged by whoever executed it.
struct StepOutcome {
  Footstep target;            ///< what the plan asked for
  Footstep landed;            ///< where the foot actually ended up (ground truth)
  bool safe = true;           ///< supported, within the controller's height/normal tolerance
  bool fell = false;          ///< the robot could not continue
  double touchdown_time_s = 0.0;
  double supported_fraction = 1.0;
  double height_error_m = 0.0;
  double normal_error_deg = 0.0;
  std::string note;
};

class Robot {
 public:
  virtual ~Robot() = default;
  /// The state estimator's current stance (may drift from ground truth).
  virtual Stance stanceEstimate() const = 0;
  /// Commands the next step at `t_s` with both feet down. The robot shifts its weight (double
  /// support) and lifts foot `target.side`; returns the liftoff time (>= t_s).
  virtual double beginStep(const Footstep& target, double t_s) = 0;
  /// Expected touchdown time of the step in swing.
  virtual double touchdownTime() const = 0;
  /// Finishes the swing; the outcome carries the touchdown time.
  virtual StepOutcome completeStep() = 0;
};

/// An axis-aligned xy rectangle of the humanoid frame: the part of the map one replanning reads.
struct MapWindow {
  Eigen::Vector2d min_xy = Eigen::Vector2d::Zero();
  Eigen::Vector2d max_xy = Eigen::Vector2d::Zero();
};

class Perception {
 public:
  virtual ~Perception() = default;
  /// Consumes every sensor frame with timestamp <= t_s (simulated clock). Called from the
  /// perception thread only.
  virtual void advanceTo(double t_s) = 0;
  /// Time of the last frame consumed.
  virtual double currentTime() const = 0;
  /// An immutable copy of the current terrain map (humanoid frame). Safe to call while
  /// advanceTo runs on another thread; nullptr while nothing has been observed.
  virtual std::shared_ptr<const Heightmap> snapshot() = 0;
  /// The cells of snapshot() that lie in `window` (same lattice), as the planner reads them at
  /// every liftoff. The default crops the whole snapshot; a pipeline that builds its map on
  /// demand overrides it to build only the window, which is what keeps liftoff latency low.
  virtual std::shared_ptr<const Heightmap> snapshotWindow(const MapWindow& window);
  /// Simulated time by which the sensor has covered its field of view once (a spinning laser
  /// needs a spindle revolution; a camera sees all at once: 0). The loop's bounded wait for
  /// terrain (autonomy.max_wait_for_map_s) counts from then.
  virtual double warmupTime() const { return 0.0; }
};

struct PlanRequest {
  Stance stance;                        ///< predicted stance at the next double support
  Side first_swing = Side::Left;        ///< the foot that moves first in the new plan
  std::shared_ptr<const RegionSet> regions;
  std::shared_ptr<const Heightmap> map;            ///< the snapshot the regions came from
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();  ///< x, y, yaw
  int max_steps = 8;
  int min_steps = 1;
  const FootstepPlan* previous = nullptr;          ///< queued plan, for warm starts
};

struct PlanOutcome {
  bool ok = false;
  FootstepPlan plan;
  std::string status;   ///< solver status ("optimal", "feasible", "infeasible: ...", ...)
  Json solver_stats = Json::object();
};

struct ValidationOutcome {
  bool valid = false;
  std::string reason;   ///< first failed check when invalid
};

struct LoopStages {
  std::function<RegionSet(const Heightmap&)> segment;
  std::function<PlanOutcome(const PlanRequest&)> plan;
  std::function<ValidationOutcome(const PlanRequest&, const FootstepPlan&)> validate;
  /// Optional: adjusts a validated plan before it is queued (foothold refinement: each step's
  /// height and normal from the map under it). Unset: plans are queued as validated.
  std::function<FootstepPlan(const PlanRequest&, const FootstepPlan&)> refine;
};

}  // namespace footfall::autonomy
