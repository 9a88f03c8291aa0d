#include "footfall/autonomy/navigation.hpp"

#include "footfall/core/angles.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/polygon.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace footfall::autonomy {
namespace {

Eigen::Vector2d direction(double heading_rad) { return {std::cos(heading_rad), std::sin(heading_rad)}; }

std::vector<Eigen::Vector2d> regionOutline(const SafeRegion& r) {
  if (!r.polygon.empty()) return r.polygon.vertices();
  // Fall back to the xy slice of the (x, y, yaw) half-spaces at the middle of the yaw range.
  const double yaw = 0.5 * (r.yaw_min_rad + r.yaw_max_rad);
  Halfspaces2 h;
  h.A = r.A.leftCols<2>();
  h.b = r.b - r.A.col(2) * yaw;
  try {
    return ConvexPolygon2::fromHalfspaces(h).vertices();
  } catch (const Error&) {
    return {};
  }
}

// Distance from p to a convex outline (0 inside); infinite for an empty outline.
double distanceToOutline(const std::vector<Eigen::Vector2d>& outline, const Eigen::Vector2d& p) {
  if (outline.empty()) return std::numeric_limits<double>::infinity();
  if (outline.size() >= 3 && ConvexPolygon2::fromVertices(outline).contains(p)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < outline.size(); ++i) {
    const Eigen::Vector2d a = outline[i], b = outline[(i + 1) % outline.size()];
    const Eigen::Vector2d ab = b - a;
    const double len2 = ab.squaredNorm();
    const double u = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (a + u * ab - p).norm());
  }
  return best;
}

}  // namespace

std::optional<double> farthestRegionExtent(const RegionSet& regions, double heading_rad) {
  const Eigen::Vector2d d = direction(heading_rad);
  std::optional<double> best;
  for (const auto& r : regions.regions)
    for (const auto& v : regionOutline(r)) {
      const double s = d.dot(v);
      if (!best || s > *best) best = s;
    }
  return best;
}

std::optional<Eigen::Vector3d> navigationGoal(const RegionSet& regions, const Eigen::Vector2d& line_origin_xy, double heading_rad,
                                              double beyond_m) {
  const auto extent = farthestRegionExtent(regions, heading_rad);
  if (!extent) return std::nullopt;
  const Eigen::Vector2d d = direction(heading_rad);
  const Eigen::Vector2d goal = line_origin_xy + (*extent + beyond_m - d.dot(line_origin_xy)) * d;
  return Eigen::Vector3d(goal.x(), goal.y(), heading_rad);
}

bool regionsAhead(const RegionSet& regions, const Stance& stance, double heading_rad, double margin_m) {
  const auto extent = farthestRegionExtent(regions, heading_rad);
  if (!extent) return false;
  const Eigen::Vector2d d = direction(heading_rad);
  const double lead = std::max(d.dot(stance.left.position.head<2>()), d.dot(stance.right.position.head<2>()));
  return *extent > lead + margin_m;
}

RegionSet regionsWithinReach(const RegionSet& regions, const Stance& stance, double heading_rad, double reach_m,
                             double yaw_window_rad) {
  RegionSet out = regions;
  out.regions.clear();
  const Eigen::Vector2d mid = stance.midpoint().head<2>();
  for (const SafeRegion& r : regions.regions) {
    const bool under_a_foot = r.id == stance.left.region_id || r.id == stance.right.region_id;
    const double half = 0.5 * (r.yaw_max_rad - r.yaw_min_rad);
    const double off = std::abs(wrapAngle(0.5 * (r.yaw_min_rad + r.yaw_max_rad) - heading_rad));
    const bool near = distanceToOutline(regionOutline(r), mid) <= reach_m;
    if (under_a_foot || (near && off <= half + yaw_window_rad)) out.regions.push_back(r);
  }
  return out;
}

MapWindow planningWindow(const Stance& stance, double heading_rad, double behind_m, double ahead_m, double half_width_m) {
  const Eigen::Vector2d d = direction(heading_rad), side(-d.y(), d.x());
  const Eigen::Vector2d mid = stance.midpoint().head<2>();
  MapWindow w;
  w.min_xy = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  w.max_xy = -w.min_xy;
  for (const double a : {-behind_m, ahead_m})
    for (const double l : {-half_width_m, half_width_m}) {
      const Eigen::Vector2d p = mid + a * d + l * side;
      w.min_xy = w.min_xy.cwiseMin(p);
      w.max_xy = w.max_xy.cwiseMax(p);
    }
  return w;
}

Heightmap cropToWindow(const Heightmap& map, const Stance& stance, double heading_rad, double behind_m, double ahead_m,
                       double half_width_m) {
  return cropToWindow(map, planningWindow(stance, heading_rad, behind_m, ahead_m, half_width_m));
}

GridGeometry cropGeometry(const GridGeometry& g, const MapWindow& window) {
  const Eigen::Vector2d &lo = window.min_xy, &hi = window.max_xy;
  // Whole cells, without letting rounding noise add a column.
  auto cell = [&](double v, double o, bool up) {
    const double u = (v - o) / g.resolution_m;
    return static_cast<int>(up ? std::ceil(u - 1e-6) : std::floor(u + 1e-6));
  };
  const int c0 = std::max(0, cell(lo.x(), g.origin.x(), false)), c1 = std::min(g.cols, cell(hi.x(), g.origin.x(), true));
  const int r0 = std::max(0, cell(lo.y(), g.origin.y(), false)), r1 = std::min(g.rows, cell(hi.y(), g.origin.y(), true));
  GridGeometry crop = g;
  if (r1 <= r0 || c1 <= c0) {
    crop.rows = crop.cols = 0;
    crop.origin = 0.5 * (lo + hi);
    return crop;
  }
  crop.rows = r1 - r0;
  crop.cols = c1 - c0;
  crop.origin = g.origin + Eigen::Vector2d(c0 * g.resolution_m, r0 * g.resolution_m);
  return crop;
}

Heightmap cropToWindow(const Heightmap& map, const MapWindow& window) {
  const GridGeometry& g = map.geometry;
  GridGeometry crop = cropGeometry(g, window);
  if (crop.rows == 0) {
    // The window misses the map: one unknown cell at its centre (segmentation finds nothing).
    crop.rows = crop.cols = 1;
    return Heightmap::allocate(crop, map.frame);
  }
  const int r0 = static_cast<int>(std::lround((crop.origin.y() - g.origin.y()) / g.resolution_m));
  const int c0 = static_cast<int>(std::lround((crop.origin.x() - g.origin.x()) / g.resolution_m));
  Heightmap out = Heightmap::allocate(crop, map.frame);
  auto copy = [&](auto& dst, const auto& src) {
    if (src.rows() == g.rows && src.cols() == g.cols) dst = src.block(r0, c0, crop.rows, crop.cols);
  };
  copy(out.height, map.height);
  copy(out.variance, map.variance);
  copy(out.observations, map.observations);
  copy(out.normal_x, map.normal_x);
  copy(out.normal_y, map.normal_y);
  copy(out.normal_z, map.normal_z);
  return out;
}

bool knownTerrainAhead(const Heightmap& map, const Stance& stance, double heading_rad, double margin_m, double min_fraction) {
  const Eigen::Vector2d d = direction(heading_rad);
  const double lead = std::max(d.dot(stance.left.position.head<2>()), d.dot(stance.right.position.head<2>())) + margin_m;
  std::int64_t ahead = 0, known = 0;
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c) {
      if (d.dot(map.geometry.cellCenter(r, c)) <= lead) continue;
      ++ahead;
      if (map.known(r, c)) ++known;
    }
  return ahead > 0 && static_cast<double>(known) >= min_fraction * static_cast<double>(ahead);
}

Stance predictStance(const Stance& current, const Footstep& target) {
  Stance next = current;
  next.foot(target.side) = target;
  return next;
}

std::shared_ptr<const Heightmap> Perception::snapshotWindow(const MapWindow& window) {
  auto map = snapshot();
  if (!map) return nullptr;
  return std::make_shared<const Heightmap>(cropToWindow(*map, window));
}

void addStanceFootholds(RegionSet& regions, const Stance& stance, double half_size_m, double half_yaw_rad) {
  if (!(half_size_m > 0) || !(half_yaw_rad >= 0) || !std::isfinite(half_size_m) || !std::isfinite(half_yaw_rad))
    fail(ErrorCategory::Input, "stance footholds: half size must be positive and half yaw non-negative, got {} m, {} rad", half_size_m,
         half_yaw_rad);
  int next_id = 0;
  for (const auto& r : regions.regions) next_id = std::max(next_id, r.id + 1);
  for (const Footstep* f : {&stance.left, &stance.right}) {
    if (!f->position.allFinite() || !std::isfinite(f->yaw_rad) || !f->normal.allFinite() || !(f->normal.z() > 1e-3)) continue;
    SafeRegion r;
    r.id = next_id++;
    r.plane = Plane::fromPointNormal(f->position, f->normal.normalized());
    const double x = f->position.x(), y = f->position.y();
    r.polygon = ConvexPolygon2::rectangle(2 * half_size_m, 2 * half_size_m, Eigen::Vector2d(x, y));
    r.yaw_min_rad = f->yaw_rad - half_yaw_rad;
    r.yaw_max_rad = f->yaw_rad + half_yaw_rad;
    r.A.resize(6, 3);
    r.A << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
    r.b.resize(6);
    r.b << x + half_size_m, -(x - half_size_m), y + half_size_m, -(y - half_size_m), r.yaw_max_rad, -r.yaw_min_rad;
    r.area_m2 = r.polygon.area();
    regions.regions.push_back(std::move(r));
  }
}

Footstep onStanceContact(const Footstep& step, const Footstep& standing, const FootConfig& foot, double margin_m) {
  if (!(margin_m > 0) || step.side != standing.side) return step;
  if (!standing.position.allFinite() || !std::isfinite(standing.yaw_rad) || !standing.normal.allFinite() || !(standing.normal.z() > 1e-3))
    return step;
  if (!step.position.allFinite() || !std::isfinite(step.yaw_rad)) return step;
  // The step's contact patch inside the standing one grown by the margin.
  const ConvexPolygon2 placed =
      ConvexPolygon2::rectangle(foot.contact_length_m, foot.contact_width_m, step.position.head<2>(), step.yaw_rad);
  const Halfspaces2 spot = ConvexPolygon2::rectangle(foot.contact_length_m + 2 * margin_m, foot.contact_width_m + 2 * margin_m,
                                                     standing.position.head<2>(), standing.yaw_rad)
                               .halfspaces();
  for (const auto& corner : placed.vertices())
    if (!spot.contains(corner, 1e-12)) return step;
  const Plane contact = Plane::fromPointNormal(standing.position, standing.normal.normalized());
  const auto z = contact.heightAt(step.position.x(), step.position.y());
  if (!z) return step;
  Footstep out = step;
  out.normal = contact.normal;
  out.position.z() = *z;
  return out;
}

}  // namespace footfall::autonomy
