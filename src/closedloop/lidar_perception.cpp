#include "footfall/closedloop/lidar_perception.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "footfall/closedloop/perception.hpp"
#include "footfall/core/pose.hpp"
#include "footfall/sim/lidar.hpp"

namespace footfall::closedloop {
namespace {

// The accumulator covers the course's extent, like the ground-truth perception: the laser
// reaches far beyond it, and terrain past the end must not look like more course.
constexpr double kGridMarginM = 0.0;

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
  moments_.assign(cells, std::array<double, 10>{});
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
      const Eigen::Vector2d centre = grid_.cellCenter((*cell)[0], (*cell)[1]);
      const double x = p.x() - centre.x(), y = p.y() - centre.y(), z = p.z();
      std::array<double, 10>& m = moments_[i];
      m[0] += 1;
      m[1] += x;
      m[2] += y;
      m[3] += z;
      m[4] += x * x;
      m[5] += x * y;
      m[6] += y * y;
      m[7] += x * z;
      m[8] += y * z;
      m[9] += z * z;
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

Heightmap LidarPerception::build(const GridGeometry& full, const GridGeometry& window) const {
  Heightmap map = Heightmap::allocate(window, "humanoid");
  // Cell centres are taken from the whole grid, so that a window's cells are bit-identical to the
  // same cells of the whole map (a centre can lie exactly on an accumulator cell's edge).
  const int r0 = static_cast<int>(std::lround((window.origin.y() - full.origin.y()) / full.resolution_m));
  const int c0 = static_cast<int>(std::lround((window.origin.x() - full.origin.x()) / full.resolution_m));
  const int k = config_.sim.lidar.map_fit_half_width_cells;
  const double res = grid_.resolution_m;
  const double noise_var = config_.sim.lidar.range_noise_m * config_.sim.lidar.range_noise_m;
  for (int r = 0; r < window.rows; ++r)
    for (int c = 0; c < window.cols; ++c) {
      const Eigen::Vector2d xy = full.cellCenter(r0 + r, c0 + c);
      const auto cell = grid_.cellAt(xy.x(), xy.y());
      if (!cell) continue;
      // Moments of the window's returns about xy: each cell's are shifted by its centre's offset.
      double n = 0, sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, syy = 0, sxz = 0, syz = 0, szz = 0;
      const Eigen::Vector2d home = grid_.cellCenter((*cell)[0], (*cell)[1]) - xy;
      for (int dr = -k; dr <= k; ++dr)
        for (int dc = -k; dc <= k; ++dc) {
          const int rr = (*cell)[0] + dr, cc = (*cell)[1] + dc;
          if (!grid_.inside(rr, cc)) continue;
          const auto& m = moments_[static_cast<std::size_t>(rr) * static_cast<std::size_t>(grid_.cols) + static_cast<std::size_t>(cc)];
          if (m[0] == 0) continue;
          const double ox = home.x() + dc * res, oy = home.y() + dr * res;
          n += m[0];
          sx += m[1] + m[0] * ox;
          sy += m[2] + m[0] * oy;
          sz += m[3];
          sxx += m[4] + 2 * ox * m[1] + m[0] * ox * ox;
          sxy += m[5] + ox * m[2] + oy * m[1] + m[0] * ox * oy;
          syy += m[6] + 2 * oy * m[2] + m[0] * oy * oy;
          sxz += m[7] + ox * m[3];
          syz += m[8] + oy * m[3];
          szz += m[9];
        }
      if (n == 0) continue;
      // z = a + b x + c y in least squares; a is the height at the cell centre. Too few returns
      // or returns on one line (a single scan line crossing the window): the mean.
      double a = sz / n, sse = std::max(0.0, szz - sz * sz / n);
      double dof = n - 1;
      if (n >= 10) {
        Eigen::Matrix3d A;
        A << n, sx, sy, sx, sxx, sxy, sy, sxy, syy;
        const Eigen::Vector3d rhs(sz, sxz, syz);
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(A);
        const double span = (2 * k + 1) * res;
        // Only where the returns spread over the whole window in both directions: a fit to a
        // cluster or to one or two scan lines extrapolates its noise to the centre.
        if (eig.eigenvalues()(0) > n * (span / 4) * (span / 4)) {
          const Eigen::Vector3d sol = A.ldlt().solve(rhs);
          a = sol(0);
          sse = std::max(0.0, szz - sol.dot(rhs));
          dof = n - 3;
        }
      }
      // The variance layer is the spread of the returns about the fit, not the variance of the
      // height estimate: an edge or a riser inside the window keeps the cell out of the
      // steppable set however many returns there are. A lone return gets the range noise.
      const double spread = dof > 0 ? sse / dof : noise_var;
      map.height(r, c) = static_cast<float>(a);
      map.variance(r, c) = static_cast<float>(spread);
      map.observations(r, c) = static_cast<int>(std::min(n, static_cast<double>(std::numeric_limits<int>::max())));
    }
  return map;
}

std::shared_ptr<const Heightmap> LidarPerception::snapshot() {
  std::lock_guard lock(mutex_);
  if (next_line_ == 0) return nullptr;
  const GridGeometry full = mapWindow(last_estimate_camera_, config_.fusion, config_.fusion.heightmap_resolution_m);
  return snapshotOn(full, full);
}

std::shared_ptr<const Heightmap> LidarPerception::snapshotWindow(const autonomy::MapWindow& window) {
  std::lock_guard lock(mutex_);
  if (next_line_ == 0) return nullptr;
  const GridGeometry full = mapWindow(last_estimate_camera_, config_.fusion, config_.fusion.heightmap_resolution_m);
  return snapshotOn(full, windowCells(full, window));
}

std::shared_ptr<const Heightmap> LidarPerception::snapshotOn(const GridGeometry& full, const GridGeometry& window) const {
  auto map = std::make_shared<Heightmap>(build(full, window));
  // The range noise of the mean of a cell's returns, about the accuracy of the map itself.
  fillStartGround(*map, start_stance_, config_.autonomy.start_ground_prior_radius_m, config_.terrain.min_observations,
                  config_.sim.lidar.range_noise_m / 3.0);
  return map;
}

Heightmap LidarPerception::accumulated() const {
  std::lock_guard lock(mutex_);
  return build(grid_, grid_);
}

}  // namespace footfall::closedloop
