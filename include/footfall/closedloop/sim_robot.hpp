#pragma once
// The simulated humanoid behind the walking loop's Robot interface. Plans are made in the
// state estimator's frame H:W; the humanoid walks in the true world, so every commanded step is
// mapped through the estimator's drift before execution and judged against ground truth.
//
// When a step is commanded, the whole step (double support, swing, touchdown) is simulated at
// once and its camera poses are recorded; the perception thread reads that timeline for the
// frames it renders, so perception and walking can run on different threads.

#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "footfall/autonomy/interfaces.hpp"
#include "footfall/core/robot.hpp"
#include "footfall/sim/humanoid.hpp"

namespace footfall::closedloop {

/// What the head camera was doing at one instant.
struct CameraSample {
  double time_s = 0.0;
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();  ///< ground truth
  Eigen::Isometry3d T_estimate_camera = Eigen::Isometry3d::Identity();///< state estimate (H:W)
  sim::CameraMotion motion;
  std::vector<sim::DynamicBox> body;  ///< the robot's own legs and feet, for rendering
};

class SimRobot : public autonomy::Robot {
 public:
  SimRobot(const RobotConfig& robot, const sim::SimConfig& sim, const sim::World& world, const Eigen::Vector2d& start_xy,
           double start_yaw_rad);

  autonomy::Stance stanceEstimate() const override;
  double beginStep(const Footstep& target, double t_s) override;
  double touchdownTime() const override;
  autonomy::StepOutcome completeStep() override;

  /// Camera state at t (thread-safe). Times after the recorded timeline return the last sample
  /// (the robot is standing still then).
  CameraSample cameraAt(double t_s) const;
  /// Camera sampling period of the recorded timeline.
  double sampleStepS() const { return sample_dt_s_; }

  /// True pelvis trajectory and the estimator's drift at each touchdown (evaluation).
  struct PoseSample {
    double time_s;
    Eigen::Isometry3d T_world_pelvis;
    Eigen::Isometry3d T_estimate_pelvis;
  };
  std::vector<PoseSample> trajectory() const;
  /// Translation of the state estimator's drift at the last touchdown.
  double driftMetres() const;
  const sim::Humanoid& humanoid() const { return *humanoid_; }

 private:
  void record(double t_s);
  Footstep toWorld(const Footstep& estimate) const;
  Footstep toEstimate(const Footstep& world) const;

  RobotConfig robot_;
  sim::SimConfig sim_;
  const sim::World& world_;
  std::unique_ptr<sim::Humanoid> humanoid_;
  sim::StateEstimator estimator_;
  double sample_dt_s_ = 0.005;
  Eigen::Isometry3d drift_ = Eigen::Isometry3d::Identity();  ///< estimator drift of the current stance
  autonomy::Stance stance_world_;                            ///< true feet, as of the last touchdown

  mutable std::mutex mutex_;
  std::vector<CameraSample> timeline_;
  std::vector<PoseSample> trajectory_;
  std::optional<autonomy::StepOutcome> pending_;
  double pending_touchdown_s_ = 0.0;
};

}  // namespace footfall::closedloop
