#pragma once
// One simulated run: the world, the stepping humanoid, the drifting state estimator and the
// stereo renderer advanced together at the camera rate. Frames come out one at a time so that
// callers (the CLI's data set writer, the closed-loop walking driver) decide what to do with them.

#include <memory>
#include <vector>

#include "footfall/core/robot.hpp"
#include "footfall/sim/humanoid.hpp"
#include "footfall/sim/render.hpp"
#include "footfall/sim/world.hpp"

namespace footfall::sim {

struct SimFrame {
  int index = 0;
  double time_s = 0.0;
  StereoFrame stereo;                              ///< includes the true left camera pose
  Eigen::Isometry3d T_world_left_estimate = Eigen::Isometry3d::Identity();  ///< from the drifting estimator
  std::vector<StepEvent> events;                   ///< liftoffs and touchdowns since the previous frame
};

class Simulation {
 public:
  Simulation(const World& world, const RobotConfig& robot, const SimConfig& config);

  Humanoid& humanoid() { return *humanoid_; }
  const Humanoid& humanoid() const { return *humanoid_; }
  const StereoRenderer& renderer() const { return renderer_; }
  const StateEstimator& estimator() const { return estimator_; }
  /// Every touchdown so far, in order.
  const std::vector<StepEvent>& touchdowns() const { return touchdowns_; }

  /// Advances one camera period (1 / rate_hz) and renders the pair (the first call renders t = 0).
  SimFrame next();
  /// Advances without rendering (events still recorded).
  std::vector<StepEvent> advance(double dt_s);

 private:
  const World& world_;
  SimConfig config_;
  StereoRenderer renderer_;
  std::unique_ptr<Humanoid> humanoid_;
  StateEstimator estimator_;
  std::vector<StepEvent> touchdowns_;
  int frame_ = 0;
};

}  // namespace footfall::sim
