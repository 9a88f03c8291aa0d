#include "footfall/sim/lidar.hpp"

#include <cmath>
#include <random>

#include "footfall/core/angles.hpp"

namespace footfall::sim {

int lidarLinesPerSweep(const SimLidarConfig& config) {
  const double sweep_s = 180.0 / config.spin_rate_deg_s;
  return std::max(1, static_cast<int>(std::floor(sweep_s * config.lines_per_s)));
}

void simulateLidarLine(const RayScene& scene, const Eigen::Isometry3d& T_world_sensor, const SimLidarConfig& config,
                       std::int64_t line, int seed, std::vector<Eigen::Vector3f>& out) {
  std::mt19937_64 rng(static_cast<std::uint64_t>(seed) * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(line) * 0xBF58476D1CE4E5B9ULL);
  std::normal_distribution<double> noise(0.0, config.range_noise_m);
  const int beams = config.beams_per_line;
  const double fov = degToRad(config.scan_fov_deg);
  const Eigen::Matrix3d R = T_world_sensor.linear();
  const Eigen::Vector3d o = T_world_sensor.translation();
  const double phi = degToRad(config.spin_rate_deg_s) * (static_cast<double>(line) / config.lines_per_s);
  // The scan plane contains the spindle (x) and the direction b, rotating about x.
  const Eigen::Vector3d a = R.col(0);
  const Eigen::Vector3d b = std::cos(phi) * R.col(2) + std::sin(phi) * R.col(1);
  for (int j = 0; j < beams; ++j) {
    const double theta = -fov / 2 + fov * j / (beams - 1);
    // theta = 0 points along b (up at phi = 0); +-90 deg along the spindle.
    const Eigen::Vector3d d = std::cos(theta) * b + std::sin(theta) * a;
    const auto hit = scene.intersect(o, d, config.max_range_m);
    // The robot's own body is filtered from the scan by its known geometry.
    if (!hit || hit->face->kind == SurfaceKind::Robot) continue;
    const double range = hit->t + noise(rng);
    out.push_back((o + range * d).cast<float>());
  }
}

std::vector<Eigen::Vector3f> simulateLidarSweep(const RayScene& scene, const Eigen::Isometry3d& T_world_sensor,
                                                const SimLidarConfig& config, int seed) {
  config.validate();
  const int lines = lidarLinesPerSweep(config);
  std::vector<std::vector<Eigen::Vector3f>> per_line(static_cast<std::size_t>(lines));
  parallelFor(lines, 0, [&](int i) { simulateLidarLine(scene, T_world_sensor, config, i, seed, per_line[static_cast<std::size_t>(i)]); });
  std::vector<Eigen::Vector3f> points;
  for (auto& l : per_line) points.insert(points.end(), l.begin(), l.end());
  return points;
}

Heightmap lidarHeightmap(const std::vector<Eigen::Vector3f>& points, const GridGeometry& geometry, int hole_fill_iterations) {
  Heightmap map = Heightmap::allocate(geometry, "world");
  GridLayer sum = GridLayer::Zero(geometry.rows, geometry.cols), sq = GridLayer::Zero(geometry.rows, geometry.cols);
  for (const auto& p : points) {
    const auto cell = geometry.cellAt(p.x(), p.y());
    if (!cell) continue;
    sum((*cell)[0], (*cell)[1]) += p.z();
    sq((*cell)[0], (*cell)[1]) += p.z() * p.z();
    map.observations((*cell)[0], (*cell)[1]) += 1;
  }
  for (int r = 0; r < geometry.rows; ++r)
    for (int c = 0; c < geometry.cols; ++c) {
      const int n = map.observations(r, c);
      if (n == 0) continue;
      const float mean = sum(r, c) / n;
      map.height(r, c) = mean;
      map.variance(r, c) = n > 1 ? std::max(0.0f, sq(r, c) / n - mean * mean) : 0.0f;
    }
  for (int it = 0; it < hole_fill_iterations; ++it) {
    GridLayer next = map.height;
    for (int r = 0; r < geometry.rows; ++r)
      for (int c = 0; c < geometry.cols; ++c) {
        if (std::isfinite(map.height(r, c))) continue;
        double s = 0;
        int n = 0;
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc)
            if (geometry.inside(r + dr, c + dc) && std::isfinite(map.height(r + dr, c + dc))) {
              s += map.height(r + dr, c + dc);
              ++n;
            }
        if (n >= 3) next(r, c) = static_cast<float>(s / n);
      }
    map.height = next;
  }
  return map;
}

}  // namespace footfall::sim
