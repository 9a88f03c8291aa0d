#pragma once
// Helpers shared by the terrain tests: hand-built blocks, the exact "patch on its segment"
// check and random foot placements inside regions.

#include <random>

#include "footfall/core/angles.hpp"
#include "footfall/core/robot.hpp"
#include "footfall/terrain/block_field.hpp"
#include "footfall/terrain/segmentation.hpp"

namespace footfall::test {

/// A block whose top spans [x0, x1] x [y0, y1] at height z (at its centre), tilted by tilt_deg
/// about the axis given by tilt_dir_rad (BlockField's convention).
inline terrain::Block block(double x0, double x1, double y0, double y1, double z, double tilt_deg = 0.0, double tilt_dir_rad = 0.0) {
  terrain::Block b;
  b.center = Eigen::Vector2d(0.5 * (x0 + x1), 0.5 * (y0 + y1));
  b.size = Eigen::Vector2d(x1 - x0, y1 - y0);
  b.top_height_m = z;
  b.tilt_rad = degToRad(tilt_deg);
  b.tilt_direction_rad = tilt_dir_rad;
  return b;
}

/// True if every point of the contact patch (2 mm lattice, edges included, shrunk by 1 um so a
/// patch flush with an edge stays inside) lies in a cell labelled `segment`.
inline bool patchOnSegment(const terrain::SegmentationResult& seg, const GridGeometry& geometry, const FootConfig& foot,
                           int segment, double x, double y, double yaw) {
  const double hl = 0.5 * foot.contact_length_m - 1e-6, hw = 0.5 * foot.contact_width_m - 1e-6;
  const int nl = static_cast<int>(std::ceil(2 * hl / 0.002)), nw = static_cast<int>(std::ceil(2 * hw / 0.002));
  const double c = std::cos(yaw), s = std::sin(yaw);
  for (int i = 0; i <= nl; ++i)
    for (int j = 0; j <= nw; ++j) {
      const double u = -hl + 2 * hl * i / nl, v = -hw + 2 * hw * j / nw;
      const auto cell = geometry.cellAt(x + c * u - s * v, y + s * u + c * v);
      if (!cell || seg.labels(cell->x(), cell->y()) != segment) return false;
    }
  return true;
}

struct PlacementStats {
  int allowed = 0;    ///< random placements the regions allow
  int off_segment = 0;///< of them, patch not fully on the region's segment
};

/// Random (x, y, yaw) in each region's polygon bounding box and yaw interval.
inline PlacementStats samplePlacements(const terrain::SegmentationResult& seg, const GridGeometry& geometry,
                                       const FootConfig& foot, int samples_per_region, unsigned seed = 7) {
  std::mt19937 rng(seed);
  PlacementStats st;
  for (std::size_t k = 0; k < seg.regions.regions.size(); ++k) {
    const SafeRegion& r = seg.regions.regions[k];
    Eigen::Vector2d lo = r.polygon.vertices().front(), hi = lo;
    for (const auto& v : r.polygon.vertices()) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    std::uniform_real_distribution<double> ux(lo.x(), hi.x()), uy(lo.y(), hi.y()), uyaw(r.yaw_min_rad, r.yaw_max_rad);
    for (int n = 0; n < samples_per_region; ++n) {
      const double x = ux(rng), y = uy(rng), yaw = uyaw(rng);
      if (!r.containsFoot(x, y, yaw)) continue;
      ++st.allowed;
      if (!patchOnSegment(seg, geometry, foot, seg.region_segment[k], x, y, yaw)) ++st.off_segment;
    }
  }
  return st;
}

}  // namespace footfall::test
