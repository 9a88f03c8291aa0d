#include "footfall/closedloop/sim_robot.hpp"

#include <algorithm>
#include <cmath>

#include "footfall/core/angles.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/pose.hpp"

namespace footfall::closedloop {
namespace {
// A step that supports less than this fraction of the sole ends the walk (the robot would
// tip over the edge); between this and the safety threshold it is an unsafe step.
constexpr double kFallSupportFraction = 0.5;
}  // namespace

SimRobot::SimRobot(const RobotConfig& robot, const sim::SimConfig& sim, const sim::World& world, const Eigen::Vector2d& start_xy,
                   double start_yaw_rad)
    : robot_(robot), sim_(sim), world_(world), estimator_(sim.estimator, sim.seed) {
  const auto [left, right] = sim::Humanoid::standingFeet(world.staticScene(), start_xy, start_yaw_rad, robot);
  humanoid_ = std::make_unique<sim::Humanoid>(robot, sim, world.staticScene(), left, right);
  stance_world_.left = left;
  stance_world_.right = right;
  record(0.0);
}

Footstep SimRobot::toWorld(const Footstep& estimate) const {
  const Eigen::Isometry3d inv = drift_.inverse();
  Footstep f = estimate;
  f.position = inv * estimate.position;
  f.normal = inv.linear() * estimate.normal;
  f.yaw_rad = wrapAngle(estimate.yaw_rad - yawOf(drift_));
  return f;
}

Footstep SimRobot::toEstimate(const Footstep& world) const {
  Footstep f = world;
  f.position = drift_ * world.position;
  f.normal = drift_.linear() * world.normal;
  f.yaw_rad = wrapAngle(world.yaw_rad + yawOf(drift_));
  return f;
}

autonomy::Stance SimRobot::stanceEstimate() const {
  // The humanoid has already simulated the step in swing; report the feet as they were at
  // liftoff until the loop completes it.
  autonomy::Stance s;
  s.left = toEstimate(stance_world_.left);
  s.right = toEstimate(stance_world_.right);
  return s;
}

void SimRobot::record(double t_s) {
  CameraSample c;
  c.time_s = t_s;
  c.T_world_camera = humanoid_->cameraPose();
  c.T_estimate_camera = estimator_.estimate(c.T_world_camera);
  c.motion = humanoid_->cameraMotion();
  if (sim_.robot_model.render_legs) c.body = humanoid_->bodyBoxes();
  const Eigen::Isometry3d pelvis = humanoid_->pelvisPose();
  std::lock_guard lock(mutex_);
  timeline_.push_back(std::move(c));
  if (trajectory_.empty() || t_s - trajectory_.back().time_s >= 0.05 - 1e-9)
    trajectory_.push_back({t_s, pelvis, estimator_.estimate(pelvis)});
}

double SimRobot::beginStep(const Footstep& target, double t_s) {
  if (pending_) fail(ErrorCategory::Internal, "SimRobot: a step was commanded while another is in swing");
  if (humanoid_->phase() != sim::GaitPhase::Standing)
    fail(ErrorCategory::Internal, "SimRobot: a step was commanded while the humanoid is not standing");
  // Stand still until the command arrives (the loop may have waited for a plan).
  while (humanoid_->time() + sample_dt_s_ <= t_s + 1e-12) {
    humanoid_->advance(sample_dt_s_);
    record(humanoid_->time());
  }
  humanoid_->setPlan({toWorld(target)});
  double liftoff_s = -1.0;
  const double limit_s = t_s + 10.0 * (robot_.gait.double_support_duration_s + robot_.gait.swing_duration_s) + 1.0;
  while (!pending_) {
    if (humanoid_->time() > limit_s) fail(ErrorCategory::Internal, "SimRobot: the humanoid did not complete the step");
    for (const sim::StepEvent& e : humanoid_->advance(sample_dt_s_)) {
      if (e.type == sim::StepEvent::Type::Liftoff) {
        liftoff_s = e.time_s;
      } else {
        autonomy::StepOutcome o;
        o.target = target;
        Footstep landed = humanoid_->foot(e.side);
        o.landed = landed;
        o.supported_fraction = e.safety.supported_fraction;
        o.height_error_m = e.safety.height_error_m;
        o.normal_error_deg = radToDeg(e.safety.normal_error_rad);
        o.safe = e.safety.safe;
        o.fell = e.safety.supported_fraction < kFallSupportFraction;
        o.note = e.safety.reason;
        o.touchdown_time_s = e.time_s;
        pending_ = o;
        pending_touchdown_s_ = e.time_s;
        estimator_.onTouchdown(humanoid_->pelvisPose());
      }
    }
    record(humanoid_->time());
  }
  if (liftoff_s < 0) fail(ErrorCategory::Internal, "SimRobot: touchdown without liftoff");
  return liftoff_s;
}

double SimRobot::touchdownTime() const {
  if (!pending_) fail(ErrorCategory::Internal, "SimRobot: no step in swing");
  return pending_touchdown_s_;
}

autonomy::StepOutcome SimRobot::completeStep() {
  if (!pending_) fail(ErrorCategory::Internal, "SimRobot: no step in swing");
  autonomy::StepOutcome o = *pending_;
  pending_.reset();
  drift_ = estimator_.drift();  // the stance estimate now includes this touchdown's drift
  stance_world_.foot(o.landed.side) = o.landed;
  return o;
}

CameraSample SimRobot::cameraAt(double t_s) const {
  std::lock_guard lock(mutex_);
  auto it = std::upper_bound(timeline_.begin(), timeline_.end(), t_s,
                             [](double t, const CameraSample& c) { return t < c.time_s; });
  if (it == timeline_.begin()) return timeline_.front();
  return *(it - 1);
}

std::vector<SimRobot::PoseSample> SimRobot::trajectory() const {
  std::lock_guard lock(mutex_);
  return trajectory_;
}

double SimRobot::driftMetres() const { return drift_.translation().norm(); }

}  // namespace footfall::closedloop
