#pragma once
// Analytic cinder-block fields: boxes with planar (possibly tilted) tops on an optional floor.
// They give exact ground truth for the segmentation tests and benchmarks (the simulator's
// courses are the full-size version) and rasterize into heightmaps.

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "footfall/core/heightmap.hpp"
#include "footfall/terrain/evaluation.hpp"

namespace footfall::terrain {

struct Block {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d size = Eigen::Vector2d(0.39, 0.19);  ///< along its own x, y
  double yaw_rad = 0.0;
  double top_height_m = 0.2;        ///< top surface height at the centre
  double tilt_rad = 0.0;            ///< top slope
  double tilt_direction_rad = 0.0;  ///< xy direction of steepest ascent

  bool contains(double x, double y) const;
  Plane topPlane() const;
};

struct BlockField {
  std::vector<Block> blocks;
  std::optional<double> floor_height_m;  ///< none: nothing outside the blocks (gaps)

  /// Highest face at (x, y): a block top (id = its index) or the floor (id = blocks.size()).
  std::optional<GroundTruthSurface> surfaceAt(double x, double y) const;
  GroundTruthQuery query() const;
  /// Heights sampled at cell centres; variance and observations filled where known.
  Heightmap rasterize(const GridGeometry& geometry, float variance_m2 = 1e-6f, int observations = 20) const;
};

/// A field like the paper's course: rows of blocks along +x (flat at climbing heights, 15 deg
/// tilted, with cracks, gaps and L-shaped steps), `length_m` long; each lane is 0.8 m wide
/// (y in [-0.4, 0.4] + 0.8 lane) on a floor at z = 0.
BlockField cinderBlockCourse(double length_m = 4.0, int lanes = 1, unsigned seed = 1);

}  // namespace footfall::terrain
