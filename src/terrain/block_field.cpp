#include "footfall/terrain/block_field.hpp"

#include <cmath>
#include <random>

#include "footfall/core/angles.hpp"

namespace footfall::terrain {

bool Block::contains(double x, double y) const {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  const double dx = x - center.x(), dy = y - center.y();
  const double u = c * dx + s * dy, v = -s * dx + c * dy;
  return std::abs(u) <= 0.5 * size.x() && std::abs(v) <= 0.5 * size.y();
}

Plane Block::topPlane() const {
  const double g = std::tan(tilt_rad);
  const double gx = g * std::cos(tilt_direction_rad), gy = g * std::sin(tilt_direction_rad);
  return Plane::fromSlope(gx, gy, top_height_m - gx * center.x() - gy * center.y());
}

std::optional<GroundTruthSurface> BlockField::surfaceAt(double x, double y) const {
  std::optional<GroundTruthSurface> best;
  double best_z = -1e300;
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    if (!blocks[i].contains(x, y)) continue;
    const Plane p = blocks[i].topPlane();
    const double z = *p.heightAt(x, y);
    if (z > best_z) {
      best_z = z;
      best = GroundTruthSurface{static_cast<int>(i), p, false};
    }
  }
  if (!best && floor_height_m) best = GroundTruthSurface{static_cast<int>(blocks.size()), Plane::fromSlope(0, 0, *floor_height_m), true};
  return best;
}

GroundTruthQuery BlockField::query() const {
  return [field = *this](double x, double y) { return field.surfaceAt(x, y); };
}

Heightmap BlockField::rasterize(const GridGeometry& geometry, float variance_m2, int observations) const {
  Heightmap map = Heightmap::allocate(geometry);
  for (int r = 0; r < geometry.rows; ++r)
    for (int c = 0; c < geometry.cols; ++c) {
      const Eigen::Vector2d p = geometry.cellCenter(r, c);
      const auto s = surfaceAt(p.x(), p.y());
      if (!s) continue;
      map.height(r, c) = static_cast<float>(*s->plane.heightAt(p.x(), p.y()));
      map.variance(r, c) = variance_m2;
      map.observations(r, c) = observations;
    }
  return map;
}

BlockField cinderBlockCourse(double length_m, int lanes, unsigned seed) {
  // Rows 0.40 m deep along x (0.39 m blocks with 1 cm cracks), each lane two blocks wide in y,
  // laid as in the paper's course: climbs, 15 deg tilts, gaps and L-shaped steps. Block edges
  // lie at odd multiples of 5 mm, so a 1 cm grid with origin (0.005, 0.005) + k cm meets them.
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> kind_dist(0, 4);
  BlockField field;
  field.floor_height_m = 0.0;
  const int rows = static_cast<int>(length_m / 0.40);
  for (int lane = 0; lane < lanes; ++lane) {
    double height = 0.1;
    const double y0 = 0.8 * lane;
    for (int i = 0; i < rows; ++i) {
      const double x = 0.2 + 0.40 * i;
      const int kind = i == 0 ? 0 : kind_dist(rng);
      if (kind == 3) continue;  // a gap (floor only)
      height = std::clamp(height + (kind == 1 ? 0.1 : kind == 2 ? -0.1 : 0.0), 0.1, 0.4);
      for (int j = 0; j < 2; ++j) {
        Block b;
        b.center = Eigen::Vector2d(x, y0 - 0.2 + 0.40 * j);
        b.size = Eigen::Vector2d(0.39, 0.39);
        b.top_height_m = height;
        if (kind == 4) {  // tilted 15 deg, alternating pitch and roll
          b.tilt_rad = degToRad(15.0);
          b.tilt_direction_rad = (i % 2 == 0) ? 0.0 : kPi / 2;
        }
        field.blocks.push_back(b);
      }
      if (kind == 1) {
        // a half block on one corner of the left block: its visible top is L-shaped
        Block l;
        l.center = Eigen::Vector2d(x + 0.1, y0 - 0.1);
        l.size = Eigen::Vector2d(0.19, 0.19);
        l.top_height_m = height + 0.1;
        field.blocks.push_back(l);
      }
    }
  }
  return field;
}

}  // namespace footfall::terrain
