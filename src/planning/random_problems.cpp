#include "footfall/planning/random_problems.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "footfall/core/error.hpp"

namespace footfall::planning {

SafeRegion blockRegion(int id, double x, double y, double z, double size_x, double size_y, double slope_x, double slope_y,
                       double yaw_min, double yaw_max, const FootConfig& foot) {
  // Half extents of the contact patch along x and y, maximised over the yaw interval.
  double ex = 0, ey = 0;
  for (int i = 0; i <= 32; ++i) {
    const double t = yaw_min + (yaw_max - yaw_min) * i / 32.0;
    ex = std::max(ex, 0.5 * foot.contact_length_m * std::abs(std::cos(t)) + 0.5 * foot.contact_width_m * std::abs(std::sin(t)));
    ey = std::max(ey, 0.5 * foot.contact_length_m * std::abs(std::sin(t)) + 0.5 * foot.contact_width_m * std::abs(std::cos(t)));
  }
  const double hx = 0.5 * size_x - ex, hy = 0.5 * size_y - ey;
  if (hx <= 0 || hy <= 0) fail(ErrorCategory::Input, "block {} ({} x {} m) is too small for the foot", id, size_x, size_y);
  SafeRegion r;
  r.id = id;
  const Eigen::Vector3d n = Eigen::Vector3d(-slope_x, -slope_y, 1.0).normalized();
  r.plane = Plane::fromPointNormal(Eigen::Vector3d(x, y, z), n);
  r.polygon = ConvexPolygon2::rectangle(size_x, size_y, Eigen::Vector2d(x, y));
  r.A.resize(6, 3);
  r.b.resize(6);
  r.A << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  r.b << x + hx, -(x - hx), y + hy, -(y - hy), yaw_max, -yaw_min;
  r.yaw_min_rad = yaw_min;
  r.yaw_max_rad = yaw_max;
  r.area_m2 = size_x * size_y;
  r.mean_observations = 0;
  return r;
}

FootstepProblem randomBlockProblem(std::uint64_t seed, int max_steps, int num_regions, const RobotConfig& robot) {
  if (num_regions < 2) fail(ErrorCategory::Input, "a block field needs at least 2 regions, got {}", num_regions);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  FootstepProblem p;
  p.max_steps = max_steps;
  const double yaw_range = 0.4;
  p.regions.regions.push_back(blockRegion(0, -0.05, 0.0, 0.0, 0.6, 0.9, 0.0, 0.0, -yaw_range, yaw_range, robot.foot));
  // Rows of blocks ahead of the pad; each row has 1-3 blocks, the field ends after num_regions.
  double x = 0.4;
  int id = 1;
  while (id < num_regions) {
    const int in_row = std::min(num_regions - id, 1 + static_cast<int>(u(rng) * 3));
    const double row_len = 0.36 + 0.1 * u(rng);
    for (int b = 0; b < in_row; ++b) {
      const double width = 0.32 + 0.2 * u(rng);
      const double y = -0.55 + 1.1 * (in_row == 1 ? u(rng) : (b + u(rng)) / in_row);
      const double z = 0.15 * u(rng);
      const bool tilted = u(rng) < 0.3;
      const double sx = tilted ? 0.27 * (u(rng) - 0.5) : 0.0, sy = tilted ? 0.27 * (u(rng) - 0.5) : 0.0;
      p.regions.regions.push_back(blockRegion(id++, x + 0.5 * row_len, y, z, row_len, width, sx, sy, -yaw_range, yaw_range, robot.foot));
    }
    x += row_len + 0.01 + 0.04 * u(rng);
  }
  p.start_left.side = Side::Left;
  p.start_left.position = Eigen::Vector3d(0.0, 0.13, 0.0);
  p.start_right.side = Side::Right;
  p.start_right.position = Eigen::Vector3d(0.0, -0.13, 0.0);
  p.goal_xy_yaw = Eigen::Vector3d(x + 0.5, 0.6 * (u(rng) - 0.5), 0.5 * (u(rng) - 0.5));
  return p;
}

}  // namespace footfall::planning
