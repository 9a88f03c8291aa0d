#include "footfall/closedloop/lidar_perception.hpp"

#include <cmath>
#include <limits>

#include "footfall/closedloop/perception.hpp"
#include "footfall/core/pose.hpp"
#include "footfall/sim/lidar.hpp"

namespace footfall::closedloop {
namespace {

constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();
// The accumulator covers the course and this much around it (state drift, the scan reaching
// beyond the course's extent).
constexpr double kGridMarginM = 1.0;

// The laser spins about the head's forward axis, level, along the camera's heading (as
// `footfall sim lidar` places it).
Eigen::Isometry3d sensorFromCamera(const Eigen::Isometry3d& T_world_camera) {
  const Eigen::Vector3d axis = T_world_camera.linear().col(2);
  const double yaw = std::hypot(axis.x(), axis.y()) > 1e-6 ? std::atan2(axis.y(), axis.x()) : 0.0;
  const Eigen::Vector3d p = T_world_camera.translation();
  return poseFromXYYaw(p.x(), p.y(), yaw, p.z());
}

}  // namespace

LidarPerception::LidarPerception(const sim::World& world, const SimRobot& robot, const Config& config, Profiler& profiler)
    : world_(world), robot_(robot), config_(config), profiler_(profiler), start_stance_(robot.stanceEstimate()) {
  config_.sim.lidar.validate();
  const Eigen::Vector4d e = world.course().extent;
  grid_ = GridGeometry::covering(e[0] - kGridMarginM, e[1] + kGridMarginM, e[2] - kGridMarginM, e[3] + kGridMarginM,
                                 config_.sim.lidar.heightmap_resolution_m);
  const auto cells = static_cast<std::size_t>(grid_.rows) * static_cast<std::size_t>(grid_.cols);
  sum_.assign(cells, 0.0);
  sum_sq_.assign(cells, 0.0);
  count_.assign(cells, 0);
}

void LidarPerception::advanceTo(double t_s) {
  const sim::SimLidarConfig& lidar = config_.sim.lidar;
  const auto last_line = static_cast<std::int64_t>(std::floor(t_s * lidar.lines_per_s + 1e-9));
  if (last_line < next_line_) return;
  ScopedTimer timer(profiler_, "lidar");
  // One scene per camera-frame interval: the legs move little in between, and every line is
  // taken from the head pose of its own instant.
  const double scene_period_s = 1.0 / config_.sim.camera.rate_hz;
  std::unique_ptr<sim::RayScene> scene;
  double scene_time_s = -1.0;
  for (std::int64_t line = next_line_; line <= last_line; ++line) {
    const double tk = static_cast<double>(line) / lidar.lines_per_s;
    const CameraSample cam = robot_.cameraAt(tk);
    if (!scene || tk - scene_time_s >= scene_period_s) {
      scene = world_.sceneAt(tk, cam.body);
      scene_time_s = tk;
    }
    line_points_.clear();
    sim::simulateLidarLine(*scene, sensorFromCamera(cam.T_world_camera), lidar, line, config_.sim.seed, line_points_);
    const Eigen::Isometry3d T_estimate_world = cam.T_estimate_camera * cam.T_world_camera.inverse();
    std::lock_guard lock(mutex_);
    for (const Eigen::Vector3f& p_world : line_points_) {
      const Eigen::Vector3d p = T_estimate_world * p_world.cast<double>();
      const auto cell = grid_.cellAt(p.x(), p.y());
      if (!cell) continue;
      const std::size_t i = static_cast<std::size_t>((*cell)[0]) * static_cast<std::size_t>(grid_.cols) + static_cast<std::size_t>((*cell)[1]);
      sum_[i] += p.z();
      sum_sq_[i] += p.z() * p.z();
      ++count_[i];
      ++points_;
    }
    last_estimate_camera_ = cam.T_estimate_camera;
    next_line_ = line + 1;
  }
  std::lock_guard lock(mutex_);
  time_s_ = std::max(time_s_, t_s);
}

double LidarPerception::currentTime() const {
  std::lock_guard lock(mutex_);
  return time_s_;
}

std::int64_t LidarPerception::pointCount() const {
  std::lock_guard lock(mutex_);
  return points_;
}

Heightmap LidarPerception::build(const GridGeometry& window) const {
  Heightmap map = Heightmap::allocate(window, "humanoid");
  for (int r = 0; r < window.rows; ++r)
    for (int c = 0; c < window.cols; ++c) {
      const Eigen::Vector2d xy = window.cellCenter(r, c);
      const auto cell = grid_.cellAt(xy.x(), xy.y());
      if (!cell) continue;
      double s = 0.0, sq = 0.0;
      std::int64_t n = 0;
      for (int dr = -1; dr <= 1; ++dr)
        for (int dc = -1; dc <= 1; ++dc) {
          const int rr = (*cell)[0] + dr, cc = (*cell)[1] + dc;
          if (!grid_.inside(rr, cc)) continue;
          const std::size_t i = static_cast<std::size_t>(rr) * static_cast<std::size_t>(grid_.cols) + static_cast<std::size_t>(cc);
          s += sum_[i];
          sq += sum_sq_[i];
          n += count_[i];
        }
      if (n == 0) continue;
      const double mean = s / static_cast<double>(n);
      // The variance layer is the spread of the returns behind the cell, not the variance of
      // their mean: an edge or a riser inside the neighbourhood shows up as spread and keeps
      // the cell out of the steppable set, however many returns there are.
      const double noise_var = config_.sim.lidar.range_noise_m * config_.sim.lidar.range_noise_m;
      const double spread = n > 1 ? std::max(0.0, sq / static_cast<double>(n) - mean * mean) : noise_var;
      map.height(r, c) = static_cast<float>(mean);
      map.variance(r, c) = static_cast<float>(spread);
      map.observations(r, c) = static_cast<int>(std::min<std::int64_t>(n, std::numeric_limits<int>::max()));
    }
  return map;
}

std::shared_ptr<const Heightmap> LidarPerception::snapshot() {
  std::lock_guard lock(mutex_);
  if (next_line_ == 0) return nullptr;
  const GridGeometry window = mapWindow(last_estimate_camera_, config_.fusion, config_.fusion.heightmap_resolution_m);
  auto map = std::make_shared<Heightmap>(build(window));
  // The range noise of the mean of a cell's returns, about the accuracy of the map itself.
  fillStartGround(*map, start_stance_, config_.autonomy.start_ground_prior_radius_m, config_.terrain.min_observations,
                  config_.sim.lidar.range_noise_m / 3.0);
  return map;
}

Heightmap LidarPerception::accumulated() const {
  std::lock_guard lock(mutex_);
  return build(grid_);
}

}  // namespace footfall::closedloop
