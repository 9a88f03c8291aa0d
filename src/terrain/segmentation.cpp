#include "footfall/terrain/segmentation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <optional>

#include <Eigen/Eigenvalues>

#include "footfall/core/angles.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/log.hpp"
#include "footfall/terrain/regions.hpp"

namespace footfall::terrain {
namespace {

using ByteLayer = Eigen::Matrix<unsigned char, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

constexpr std::array<std::array<int, 2>, 4> kNeighbours4 = {{{-1, 0}, {1, 0}, {0, -1}, {0, 1}}};

Eigen::Vector3d cellPoint(const Heightmap& map, int r, int c) {
  const Eigen::Vector2d xy = map.geometry.cellCenter(r, c);
  return {xy.x(), xy.y(), static_cast<double>(map.height(r, c))};
}

double cellSigma(const Heightmap& map, int r, int c) {
  if (map.variance.size() == 0) return 0.0;
  const float v = map.variance(r, c);
  return std::isfinite(v) && v > 0 ? std::sqrt(static_cast<double>(v)) : 0.0;
}

/// Height continuity between neighbours: the step from i to j, minus what the slope at i predicts.
bool continuous(const Heightmap& map, double slope_x, double slope_y, int ri, int ci, int rj, int cj, double max_step) {
  const double res = map.geometry.resolution_m;
  const double predicted = slope_x * (cj - ci) * res + slope_y * (rj - ri) * res;
  return std::abs(static_cast<double>(map.height(rj, cj)) - map.height(ri, ci) - predicted) <= max_step;
}

/// Total least-squares plane of the cell centres (as core's fitPlane, without copying the
/// points: two passes over the cells).
std::optional<PlaneFit> fitCells(const Heightmap& map, const std::vector<Eigen::Vector2i>& cells) {
  if (cells.size() < 3) return std::nullopt;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : cells) centroid += cellPoint(map, p.x(), p.y());
  centroid /= static_cast<double>(cells.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : cells) {
    const Eigen::Vector3d d = cellPoint(map, p.x(), p.y()) - centroid;
    scatter.noalias() += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  const Eigen::Vector3d ev = eig.eigenvalues();
  if (!(ev(1) > 1e-12 * std::max(1.0, ev(2)))) return std::nullopt;  // collinear cells
  PlaneFit fit;
  fit.plane = Plane::fromPointNormal(centroid, eig.eigenvectors().col(0)).orientedUp();
  fit.num_points = cells.size();
  double sum_sq = 0.0;
  for (const auto& p : cells) {
    const double r = std::abs(fit.plane.signedDistance(cellPoint(map, p.x(), p.y())));
    sum_sq += r * r;
    fit.max_residual_m = std::max(fit.max_residual_m, r);
  }
  fit.rms_residual_m = std::sqrt(sum_sq / static_cast<double>(cells.size()));
  return fit;
}

}  // namespace

ConvexPolygon2 contactPatch(const FootConfig& foot) {
  return ConvexPolygon2::rectangle(foot.contact_length_m, foot.contact_width_m);
}

SurfaceAnalysis analyzeSurface(const Heightmap& map, const TerrainConfig& config) {
  const int R = map.geometry.rows, C = map.geometry.cols;
  const double res = map.geometry.resolution_m;
  SurfaceAnalysis s;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  s.normal_x = GridLayer::Constant(R, C, nan);
  s.normal_y = GridLayer::Constant(R, C, nan);
  s.normal_z = GridLayer::Constant(R, C, nan);
  s.residual_m = GridLayer::Constant(R, C, nan);
  s.slope_x = GridLayer::Constant(R, C, nan);
  s.slope_y = GridLayer::Constant(R, C, nan);
  s.gated = ByteLayer::Zero(R, C);
  s.planar = ByteLayer::Zero(R, C);

  // A layer that carries no information (absent, all NaN or all zero) is not used for gating:
  // ground-truth rasters have neither variance nor observation counts.
  const bool use_obs = map.observations.size() != 0 && map.observations.maxCoeff() > 0;
  const bool use_var = map.variance.size() != 0 && map.variance.unaryExpr([](float v) { return std::isfinite(v) ? 1.0f : 0.0f; }).sum() > 0;
  double z_sum = 0.0;
  long long z_count = 0;
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c) {
      const float z = map.height(r, c);
      if (!std::isfinite(z)) continue;
      // A cell with exactly zero variance is ground truth (simulator rasters): its single
      // "observation" is not a confidence, so the observation gate does not apply to it.
      const bool exact = use_var && map.variance(r, c) == 0.0f;
      if (use_obs && !exact && map.observations(r, c) < config.min_observations) continue;
      if (use_var) {
        const float v = map.variance(r, c);
        if (!std::isfinite(v) || v > config.max_height_variance_m2) continue;
      }
      s.gated(r, c) = 1;
      z_sum += z;
      ++z_count;
    }
  if (z_count == 0) return s;
  const double z_ref = z_sum / static_cast<double>(z_count);

  // Sliding-window sums of the moments (1, x, y, z, xx, xy, yy, xz, yz, zz) of the gated cells,
  // x/y in cell units: per column a running sum over the window's rows, then a running sum
  // along the row, so every window's least-squares plane z = a x + b y + c costs O(1) and the
  // memory is one row (a full integral image would be 80 bytes per cell).
  constexpr int K = 10;
  const int half = std::max(1, static_cast<int>(std::lround(config.normal_radius_m / res)));
  const double cos_max_slope = std::cos(degToRad(config.max_slope_deg));
  std::vector<std::array<double, K>> column(static_cast<std::size_t>(C), std::array<double, K>{});
  auto addRow = [&](int r, double sign) {
    for (int c = 0; c < C; ++c) {
      if (!s.gated(r, c)) continue;
      const double x = c, y = r, z = map.height(r, c) - z_ref;
      const std::array<double, K> m = {1, x, y, z, x * x, x * y, y * y, x * z, y * z, z * z};
      auto& col = column[static_cast<std::size_t>(c)];
      for (int k = 0; k < K; ++k) col[k] += sign * m[k];
    }
  };
  for (int r = 0; r < std::min(R, half); ++r) addRow(r, 1.0);
  for (int r = 0; r < R; ++r) {
    if (r + half < R) addRow(r + half, 1.0);
    if (r - half - 1 >= 0) addRow(r - half - 1, -1.0);
    std::array<double, K> m{};
    for (int c = 0; c < std::min(C, half); ++c)
      for (int k = 0; k < K; ++k) m[k] += column[static_cast<std::size_t>(c)][k];
    for (int c = 0; c < C; ++c) {
      if (c + half < C)
        for (int k = 0; k < K; ++k) m[k] += column[static_cast<std::size_t>(c + half)][k];
      if (c - half - 1 >= 0)
        for (int k = 0; k < K; ++k) m[k] -= column[static_cast<std::size_t>(c - half - 1)][k];
      if (!s.gated(r, c)) continue;
      const double n = std::round(m[0]);
      if (n < 6) continue;
      const double mx = m[1] / n, my = m[2] / n, mz = m[3] / n;
      const double cxx = m[4] / n - mx * mx, cxy = m[5] / n - mx * my, cyy = m[6] / n - my * my;
      const double cxz = m[7] / n - mx * mz, cyz = m[8] / n - my * mz, czz = m[9] / n - mz * mz;
      const double det = cxx * cyy - cxy * cxy;
      if (!(det > 1e-6 * (cxx + cyy) * (cxx + cyy)) || cxx < 0.2 || cyy < 0.2) continue;  // window spans ~one line
      const double ga = (cyy * cxz - cxy * cyz) / det, gb = (cxx * cyz - cxy * cxz) / det;
      const double var = std::max(0.0, czz - ga * cxz - gb * cyz);
      const double sx = ga / res, sy = gb / res;
      const double norm = std::sqrt(1.0 + sx * sx + sy * sy);
      s.slope_x(r, c) = static_cast<float>(sx);
      s.slope_y(r, c) = static_cast<float>(sy);
      s.normal_x(r, c) = static_cast<float>(-sx / norm);
      s.normal_y(r, c) = static_cast<float>(-sy / norm);
      s.normal_z(r, c) = static_cast<float>(1.0 / norm);
      const double residual = std::sqrt(var) / norm;  // vertical RMS -> distance to the plane
      s.residual_m(r, c) = static_cast<float>(residual);
      if (residual <= config.max_fit_residual_m && 1.0 / norm >= cos_max_slope) s.planar(r, c) = 1;
    }
  }
  return s;
}

SegmentationResult segmentTerrain(const Heightmap& map, const TerrainConfig& config, const FootConfig& foot, RegionShape shape) {
  config.validate();
  foot.validate();
  SegmentationResult out;
  out.regions.frame = map.frame;
  if (map.geometry.rows <= 0 || map.geometry.cols <= 0 || map.height.size() == 0) {
    log().warn("segmentation: the heightmap is empty; no regions");
    return out;
  }
  map.validate();
  const int R = map.geometry.rows, C = map.geometry.cols;
  const double res = map.geometry.resolution_m, cell_area = res * res;
  out.labels = GridCountLayer::Constant(R, C, -1);
  out.surface = analyzeSurface(map, config);
  const SurfaceAnalysis& s = out.surface;
  if (s.gated.cast<int>().sum() == 0) {
    log().warn("segmentation: no cell of the {} x {} heightmap is known and well observed; no regions", R, C);
    return out;
  }

  // 3a. Connected components of planar cells with similar normals and continuous heights.
  GridCountLayer& label = out.labels;
  const double cos_normal = std::cos(degToRad(config.max_normal_difference_deg));
  std::vector<std::vector<Eigen::Vector2i>> clusters;
  std::deque<Eigen::Vector2i> queue;
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c) {
      if (!s.planar(r, c) || label(r, c) >= 0) continue;
      const int id = static_cast<int>(clusters.size());
      clusters.emplace_back();
      label(r, c) = id;
      queue.push_back({r, c});
      // Normals are compared with the cluster's mean normal, not the neighbour's, so that the
      // gradual normals of windows straddling a kink (flat block next to a tilted one) do not
      // chain the two faces into one cluster.
      Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();
      while (!queue.empty()) {
        const Eigen::Vector2i p = queue.front();
        queue.pop_front();
        clusters.back().push_back(p);
        normal_sum += Eigen::Vector3d(s.normal_x(p.x(), p.y()), s.normal_y(p.x(), p.y()), s.normal_z(p.x(), p.y()));
        const Eigen::Vector3d mean_normal = normal_sum.normalized();
        for (const auto& d : kNeighbours4) {
          const int rr = p.x() + d[0], cc = p.y() + d[1];
          if (rr < 0 || cc < 0 || rr >= R || cc >= C || !s.planar(rr, cc) || label(rr, cc) >= 0) continue;
          const Eigen::Vector3d nj(s.normal_x(rr, cc), s.normal_y(rr, cc), s.normal_z(rr, cc));
          if (mean_normal.dot(nj) < cos_normal) continue;
          if (!continuous(map, s.slope_x(p.x(), p.y()), s.slope_y(p.x(), p.y()), p.x(), p.y(), rr, cc, config.max_height_step_m)) continue;
          label(rr, cc) = id;
          queue.push_back({rr, cc});
        }
      }
    }

  // 3b. Core planes; tiny clusters (noise) are released before growing.
  const std::size_t min_core_cells = std::max<std::size_t>(6, static_cast<std::size_t>(0.25 * config.min_segment_area_m2 / cell_area));
  std::vector<Plane> core_plane(clusters.size());
  std::vector<bool> alive(clusters.size(), false);
  for (std::size_t k = 0; k < clusters.size(); ++k) {
    if (clusters[k].size() >= min_core_cells) {
      const auto fit = fitCells(map, clusters[k]);
      alive[k] = fit && fit->plane.normal.z() > 1e-3;
      if (alive[k]) core_plane[k] = fit->plane;
    }
    if (!alive[k])
      for (const auto& p : clusters[k]) label(p.x(), p.y()) = -1;
  }

  // 3c. Grow every segment at once (breadth first, so contested cells go to the nearer one) over
  // gated cells that lie on its plane: the edge cells whose local windows straddle a step.
  for (std::size_t k = 0; k < clusters.size(); ++k)
    if (alive[k])
      for (const auto& p : clusters[k]) queue.push_back(p);
  while (!queue.empty()) {
    const Eigen::Vector2i p = queue.front();
    queue.pop_front();
    const int id = label(p.x(), p.y());
    const Plane& plane = core_plane[static_cast<std::size_t>(id)];
    const double sx = -plane.normal.x() / plane.normal.z(), sy = -plane.normal.y() / plane.normal.z();
    for (const auto& d : kNeighbours4) {
      const int rr = p.x() + d[0], cc = p.y() + d[1];
      if (rr < 0 || cc < 0 || rr >= R || cc >= C || !s.gated(rr, cc) || label(rr, cc) >= 0) continue;
      const Eigen::Vector3d q = cellPoint(map, rr, cc);
      const double dz = q.z() - *plane.heightAt(q.x(), q.y());
      if (std::abs(dz) > config.grow_tolerance_m + 2.0 * cellSigma(map, rr, cc)) continue;
      if (!continuous(map, sx, sy, p.x(), p.y(), rr, cc, config.max_height_step_m)) continue;
      label(rr, cc) = id;
      clusters[static_cast<std::size_t>(id)].push_back({rr, cc});
      queue.push_back({rr, cc});
    }
  }

  // 4. Segment planes with residual and slope checks, floor removal, size filter.
  std::vector<Segment> segments;
  const double cos_max_slope = std::cos(degToRad(config.max_slope_deg));
  for (std::size_t k = 0; k < clusters.size(); ++k) {
    if (!alive[k]) continue;
    Segment seg;
    seg.cells = std::move(clusters[k]);
    seg.area_m2 = static_cast<double>(seg.cells.size()) * cell_area;
    bool keep = seg.area_m2 >= config.min_segment_area_m2;
    if (keep) {
      double obs = 0.0;
      if (map.observations.size() != 0)
        for (const auto& p : seg.cells) obs += map.observations(p.x(), p.y());
      seg.mean_observations = obs / static_cast<double>(seg.cells.size());
      const auto fit = fitCells(map, seg.cells);
      if (!fit) continue;
      seg.fit = *fit;
      keep = seg.fit.rms_residual_m <= config.max_fit_residual_m && seg.fit.plane.normal.z() >= cos_max_slope;
      if (!keep)
        log().debug("segmentation: dropped a segment of {} cells (plane RMS {:.4f} m, tilt {:.1f} deg)", seg.cells.size(),
                    seg.fit.rms_residual_m, radToDeg(seg.fit.plane.tiltRad()));
    }
    if (keep) segments.push_back(std::move(seg));
  }
  if (config.remove_ground) {
    // The floor is known in the humanoid frame (the robot stands on it): drop near-horizontal
    // segments at its level, as the paper did before fitting regions.
    std::erase_if(segments, [&](const Segment& seg) {
      double mean_z = 0.0;
      for (const auto& p : seg.cells) mean_z += map.height(p.x(), p.y());
      mean_z /= static_cast<double>(seg.cells.size());
      return std::abs(mean_z - config.ground_height_m) <= config.ground_tolerance_m && seg.fit.plane.tiltRad() <= degToRad(5.0);
    });
  }
  label.setConstant(-1);
  for (std::size_t k = 0; k < segments.size(); ++k) {
    segments[k].id = static_cast<int>(k);
    for (const auto& p : segments[k].cells) label(p.x(), p.y()) = static_cast<int>(k);
  }

  // 5-6. Convex regions per segment, foot shrinkage per yaw interval.
  const ConvexPolygon2 patch = contactPatch(foot);
  const double h = config.course_heading_rad, w = config.yaw_half_range_rad;
  for (std::size_t k = 0; k < segments.size(); ++k) {
    Segment& seg = segments[k];
    const CellMask mask = CellMask::fromCells(map.geometry, seg.cells);
    seg.dominant_direction_rad = dominantDirection(mask, h);
    std::vector<std::array<double, 2>> intervals = {{h - w, h + w}};
    if (std::abs(seg.dominant_direction_rad - h) > config.yaw_merge_rad)
      intervals.push_back({seg.dominant_direction_rad - w, seg.dominant_direction_rad + w});

    std::vector<ConvexPolygon2> polygons;
    if (shape == RegionShape::ConvexHull) {
      polygons.push_back(convexHullRegion(mask));
    } else {
      InnerRegionOptions opt;
      opt.max_regions = config.max_regions_per_segment;
      opt.min_new_coverage = config.min_new_coverage;
      const double dir = seg.dominant_direction_rad;
      opt.direction_rad = std::abs(std::remainder(dir, kPi / 2)) < 1e-9 ? 0.0 : dir;
      opt.foot_half_extents = Eigen::Vector2d::Zero();
      for (const auto& iv : intervals)
        opt.foot_half_extents = opt.foot_half_extents.cwiseMax(sweptFootExtents(patch, opt.direction_rad, iv[0], iv[1]));
      polygons = innerConvexRegions(mask, opt);
    }
    for (const ConvexPolygon2& poly : polygons) {
      if (poly.empty() || poly.area() < config.min_region_area_m2) continue;
      double obs = 0.0;
      int n_obs = 0;
      const Halfspaces2 poly_h = poly.halfspaces();
      if (map.observations.size() != 0)
        for (const auto& p : seg.cells)
          if (poly_h.contains(map.geometry.cellCenter(p.x(), p.y()), 1e-12)) {
            obs += map.observations(p.x(), p.y());
            ++n_obs;
          }
      for (const auto& iv : intervals) {
        const FootHalfspaces fh = shrinkForFoot(poly, patch, iv[0], iv[1]);
        const ConvexPolygon2 centres = footCentreSet(fh, 0.5 * (iv[0] + iv[1]));
        if (centres.empty()) continue;  // the region is smaller than a foot
        SafeRegion region;
        region.id = static_cast<int>(out.regions.regions.size());
        region.plane = seg.fit.plane;
        region.polygon = poly;
        region.A = fh.A;
        region.b = fh.b;
        region.yaw_min_rad = iv[0];
        region.yaw_max_rad = iv[1];
        region.area_m2 = poly.area();
        region.mean_observations = n_obs > 0 ? obs / n_obs : seg.mean_observations;
        out.regions.regions.push_back(std::move(region));
        out.region_segment.push_back(static_cast<int>(k));
      }
    }
  }
  out.segments = std::move(segments);
  if (out.regions.regions.empty()) log().warn("segmentation: no steppable region found in the {} x {} heightmap", R, C);
  return out;
}

}  // namespace footfall::terrain
