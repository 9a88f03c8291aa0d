#pragma once
// Kinematic stepping humanoid: executes a queue of footsteps with the gait timings of
// RobotConfig (double support, then swing), moves pelvis and head over the stance foot with sway
// and bounce, shakes the head at each impact, and reports liftoff and touchdown events with a
// ground-truth safety check of every step. Also: the simulated state estimator with drift.

#include <deque>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "footfall/core/footstep.hpp"
#include "footfall/core/robot.hpp"
#include "footfall/sim/config.hpp"
#include "footfall/sim/render.hpp"
#include "footfall/sim/world.hpp"

namespace footfall::sim {

/// Ground-truth check of a commanded footstep against the face it lands on (DESIGN.md §7).
struct StepSafety {
  double supported_fraction = 0.0;  ///< of the contact patch
  double height_error_m = 0.0;      ///< |commanded z - true surface height at the commanded xy|
  double normal_error_rad = 0.0;    ///< angle between commanded and true surface normal
  bool safe = false;
  std::string reason;               ///< empty when safe, else which limit failed
  Eigen::Vector3d landed_position = Eigen::Vector3d::Zero();  ///< where the sole actually rests
  Eigen::Vector3d landed_normal = Eigen::Vector3d::UnitZ();
};

StepSafety checkStepSafety(const RayScene& terrain, const Footstep& commanded, const FootConfig& foot, const SimSafetyConfig& config);

/// A footstep placed on the ground truth at (x, y, yaw): z and normal from the supporting plane.
/// nullopt when nothing supports it.
std::optional<Footstep> footstepOnTerrain(const RayScene& terrain, Side side, double x, double y, double yaw_rad,
                                          const FootConfig& foot);

struct StepEvent {
  enum class Type { Liftoff, Touchdown };
  Type type = Type::Liftoff;
  Side side = Side::Left;
  Footstep target;      ///< the commanded step
  double time_s = 0.0;
  int step_index = 0;   ///< 0-based count of executed steps
  StepSafety safety;    ///< touchdown only
};

enum class GaitPhase { Standing, DoubleSupport, Swing };

class Humanoid {
 public:
  /// Starts standing on `left` and `right`. `terrain` (ground truth) is used for swing clearance
  /// and the touchdown safety check; it must outlive the humanoid.
  Humanoid(const RobotConfig& robot, const SimConfig& sim, const RayScene& terrain, const Footstep& left, const Footstep& right);

  /// Feet standing at start (midpoint xy, heading yaw, nominal width), placed on the terrain.
  static std::pair<Footstep, Footstep> standingFeet(const RayScene& terrain, const Eigen::Vector2d& mid_xy, double yaw_rad,
                                                    const RobotConfig& robot);

  /// Replaces every queued step that has not lifted off yet (the step in swing is kept).
  void setPlan(const std::vector<Footstep>& steps);
  void appendStep(const Footstep& step) { queue_.push_back(step); }

  /// Advances the simulation by dt and returns the events that happened in (t, t + dt].
  std::vector<StepEvent> advance(double dt_s);

  double time() const { return time_s_; }
  GaitPhase phase() const { return phase_; }
  const std::deque<Footstep>& queue() const { return queue_; }
  std::optional<Footstep> swingTarget() const;
  /// Resting (or last landed) footstep of each side.
  const Footstep& foot(Side side) const { return side == Side::Left ? left_ : right_; }
  /// Current sole pose of a foot (moving during swing).
  Eigen::Isometry3d footPose(Side side) const;
  Eigen::Isometry3d pelvisPose() const;
  /// True head camera pose (OpenCV frame), including the impact shake.
  Eigen::Isometry3d cameraPose() const;
  /// Camera velocity by finite differences (for motion blur).
  CameraMotion cameraMotion(double dt_s = 0.005) const;
  /// Leg, foot and pelvis boxes for rendering (kind Robot).
  std::vector<DynamicBox> bodyBoxes() const;
  int stepsTaken() const { return steps_taken_; }
  /// Time spent standing with an empty queue after the first step (a "stop").
  double standingTime() const { return standing_time_s_; }

 private:
  Eigen::Isometry3d pelvisPoseAt(double t) const;
  Eigen::Isometry3d cameraPoseAt(double t) const;
  Eigen::Isometry3d swingPoseAt(double s) const;
  double weightAt(double t) const;
  void startPhase(GaitPhase phase, double duration_s);

  RobotConfig robot_;
  SimRobotModelConfig body_;
  SimSafetyConfig safety_;
  const RayScene& terrain_;
  Footstep left_, right_;
  std::deque<Footstep> queue_;
  GaitPhase phase_ = GaitPhase::Standing;
  double time_s_ = 0.0;
  double phase_start_s_ = 0.0;
  double phase_duration_s_ = 0.0;
  double weight_start_ = 0.0, weight_target_ = 0.0;
  std::optional<Footstep> swing_target_;
  Footstep swing_start_;
  Footstep swing_commanded_;
  StepSafety swing_safety_;
  double swing_apex_m_ = 0.0;
  double last_touchdown_s_ = -1e9;
  int steps_taken_ = 0;
  double standing_time_s_ = 0.0;
};

/// Simulated state estimator: the true pose with a drift that grows at every touchdown
/// (random horizontal and vertical increments plus a yaw bias and random walk about the
/// robot's position). The true pose stays with the simulator, for evaluation only.
class StateEstimator {
 public:
  StateEstimator(const SimEstimatorConfig& config, int seed);
  /// Call at every touchdown with the true pelvis pose.
  void onTouchdown(const Eigen::Isometry3d& T_world_pelvis);
  /// Estimated pose of anything given its true world pose: drift * T_true.
  Eigen::Isometry3d estimate(const Eigen::Isometry3d& T_world_true) const { return drift_ * T_world_true; }
  const Eigen::Isometry3d& drift() const { return drift_; }

 private:
  SimEstimatorConfig config_;
  std::mt19937_64 rng_;
  Eigen::Isometry3d drift_ = Eigen::Isometry3d::Identity();
};

}  // namespace footfall::sim
