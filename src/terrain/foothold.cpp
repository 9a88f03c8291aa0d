#include "footfall/terrain/foothold.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "footfall/core/angles.hpp"
#include "footfall/core/error.hpp"

namespace footfall::terrain {

std::optional<FootholdFit> fitFoothold(const Heightmap& map, const Footstep& step, const FootConfig& foot,
                                       const FootholdFitOptions& options) {
  const GridGeometry& g = map.geometry;
  if (g.rows <= 0 || g.cols <= 0 || !step.position.allFinite() || !std::isfinite(step.yaw_rad)) return std::nullopt;
  const double c = std::cos(step.yaw_rad), s = std::sin(step.yaw_rad);
  const double hl = 0.5 * foot.contact_length_m, hw = 0.5 * foot.contact_width_m;
  // Bounding box of the rotated patch, in cells.
  const double ex = std::abs(c) * hl + std::abs(s) * hw, ey = std::abs(s) * hl + std::abs(c) * hw;
  const double px = step.position.x(), py = step.position.y();
  const int c0 = static_cast<int>(std::floor((px - ex - g.origin.x()) / g.resolution_m));
  const int c1 = static_cast<int>(std::floor((px + ex - g.origin.x()) / g.resolution_m));
  const int r0 = static_cast<int>(std::floor((py - ey - g.origin.y()) / g.resolution_m));
  const int r1 = static_cast<int>(std::floor((py + ey - g.origin.y()) / g.resolution_m));
  std::vector<Eigen::Vector3d> points;
  int under = 0;
  for (int r = r0; r <= r1; ++r)
    for (int col = c0; col <= c1; ++col) {
      const Eigen::Vector2d p = g.cellCenter(r, col);
      const double dx = p.x() - px, dy = p.y() - py;
      if (std::abs(c * dx + s * dy) > hl || std::abs(-s * dx + c * dy) > hw) continue;
      ++under;  // cells off the map count as unknown
      if (!g.inside(r, col)) continue;
      const float h = map.height(r, col);
      if (std::isfinite(h)) points.emplace_back(p.x(), p.y(), static_cast<double>(h));
    }
  if (under == 0) return std::nullopt;
  FootholdFit out;
  out.cells = static_cast<int>(points.size());
  out.known_fraction = static_cast<double>(points.size()) / under;
  if (out.known_fraction < options.min_known_fraction || points.size() < 3) return std::nullopt;
  PlaneFit fit;
  try {
    fit = fitPlane(points);
  } catch (const Error&) {
    return std::nullopt;  // collinear cells (a patch one cell wide)
  }
  if (!(fit.rms_residual_m <= options.max_residual_m)) return std::nullopt;
  const auto z = fit.plane.heightAt(px, py);
  if (!z) return std::nullopt;
  out.plane = fit.plane;
  out.height_m = *z;
  out.rms_residual_m = fit.rms_residual_m;
  return out;
}

Footstep refineFoothold(const Heightmap& map, const Footstep& step, const FootConfig& foot, const FootholdFitOptions& options) {
  const auto fit = fitFoothold(map, step, foot, options);
  if (!fit) return step;
  const Eigen::Vector3d planned = step.normal.normalized();
  const double change = std::acos(std::clamp(planned.dot(fit->plane.normal), -1.0, 1.0));
  if (change > degToRad(options.max_tilt_change_deg) || std::abs(fit->height_m - step.position.z()) > options.max_height_change_m)
    return step;
  Footstep out = step;
  out.position.z() = fit->height_m;
  out.normal = fit->plane.normal;
  return out;
}

}  // namespace footfall::terrain
