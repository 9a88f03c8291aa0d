#include "footfall/sim/simulation.hpp"

namespace footfall::sim {

Simulation::Simulation(const World& world, const RobotConfig& robot, const SimConfig& config)
    : world_(world), config_(config), renderer_(world, config), estimator_(config.estimator, config.seed) {
  const auto [left, right] =
      Humanoid::standingFeet(world.staticScene(), world.course().start_xy, world.course().start_yaw_rad, robot);
  humanoid_ = std::make_unique<Humanoid>(robot, config, world.staticScene(), left, right);
}

std::vector<StepEvent> Simulation::advance(double dt_s) {
  std::vector<StepEvent> events = humanoid_->advance(dt_s);
  for (const auto& e : events)
    if (e.type == StepEvent::Type::Touchdown) {
      // The drift grows at touchdown (kinematic odometry error per step, paper Sect. II).
      estimator_.onTouchdown(humanoid_->pelvisPose());
      touchdowns_.push_back(e);
    }
  return events;
}

SimFrame Simulation::next() {
  SimFrame f;
  if (frame_ > 0) f.events = advance(1.0 / config_.camera.rate_hz);
  f.index = frame_++;
  f.time_s = humanoid_->time();
  const std::vector<DynamicBox> body = config_.robot_model.render_legs ? humanoid_->bodyBoxes() : std::vector<DynamicBox>{};
  const auto scene = world_.sceneAt(f.time_s, body);
  const Eigen::Isometry3d T_world_left = humanoid_->cameraPose();
  const CameraMotion motion = config_.camera.motion_blur ? humanoid_->cameraMotion() : CameraMotion{};
  f.stereo = renderer_.render(*scene, T_world_left, f.index, motion);
  f.T_world_left_estimate = estimator_.estimate(T_world_left);
  return f;
}

}  // namespace footfall::sim
