#pragma once
// Terrain heightmap read straight out of the TSDF (Sect. III-C): the top surface of every
// column (first + to - zero crossing from above, sub-voxel by linear interpolation), moved into
// the humanoid frame by the paper's Eq. 1 so that the map agrees with the kinematic state
// estimate the walking controller uses.

#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "footfall/core/heightmap.hpp"
#include "footfall/fusion/tsdf_volume.hpp"

namespace footfall::fusion {

/// Eq. 1: T_HW_CW = T_HW_cam * T_CW_cam^-1 — the transform from the camera-tracking frame C:W
/// (where the map is fused) to the humanoid frame H:W (where the state estimator lives), given
/// the same camera's pose in both.
Eigen::Isometry3d humanoidFromTracking(const Eigen::Isometry3d& T_HW_cam, const Eigen::Isometry3d& T_CW_cam);

struct HeightmapExtractionOptions {
  double resolution_m = 0.01;
  double min_weight = 1.0;
  int min_observations = 8;
  double weight_reference_sigma_m = 0.01;  ///< variance = s_ref^2 / W + voxel^2 / 12
  /// A + to - crossing whose SDF values differ by more than this is an occlusion shadow's edge,
  /// not a surface (FusionConfig::heightmap_max_crossing_step_voxels); 0 = every crossing counts.
  double max_crossing_step_m = 0.0;
  /// Columns on which fewer frames put a measured point stay unknown
  /// (FusionConfig::heightmap_min_seen_frames); 0 = every column counts.
  int min_seen_frames = 0;
  /// Output grid in the humanoid frame; default: the window's footprint mapped into H:W.
  std::optional<GridGeometry> geometry;

  static HeightmapExtractionOptions fromConfig(const FusionConfig& config);
};

/// The grid extract() fills by default: the window's footprint mapped into H:W, on the lattice of
/// `resolution_m` (so a sub-window taken from it has the same cells as the whole map).
GridGeometry heightmapFootprint(const TsdfVolume& volume, const Eigen::Isometry3d& T_HW_CW, double resolution_m);

/// Top-surface columns of the window at voxel resolution (frame C:W). Kept as an object so that
/// its buffers are reused from frame to frame. Only the columns the requested grid can reach
/// are scanned, so a sub-window of the volume costs in proportion to its area.
class HeightmapExtractor {
 public:
  /// Heightmap of `volume` in the humanoid frame. Cells with no gated zero crossing are NaN.
  Heightmap extract(const TsdfVolume& volume, const Eigen::Isometry3d& T_HW_CW, const HeightmapExtractionOptions& options);
  /// Columns scanned by the last extract() (window-relative voxel columns, for tests).
  int scannedColumns() const { return cw_ * ch_; }

 private:
  /// Scans the columns [cx0, cx1) x [cy0, cy1) (window-relative) top-down, block by block.
  void scanColumns(const TsdfVolume& volume, const HeightmapExtractionOptions& options, int cx0, int cy0, int cx1, int cy1);
  /// Column surface at world xy (C:W): nearest column, or bilinear when the four agree.
  bool columnAt(double x, double y, float& z, float& var, int& obs, Eigen::Vector3f& n) const;

  int nx_ = 0, ny_ = 0;  ///< columns of the whole window
  int cx0_ = 0, cy0_ = 0, cw_ = 0, ch_ = 0;  ///< scanned region (window-relative columns)
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();  ///< xy of the window's min corner
  double vs_ = 0.01;
  std::vector<float> z_, var_;
  std::vector<int> obs_;
  std::vector<Eigen::Vector3f> normal_;
  std::vector<const Voxel*> column_blocks_;  ///< per worker: the blocks of one block column
  std::vector<std::uint8_t> column_free_;     ///< per worker: which of them hold free space only
};

/// Convenience wrapper around HeightmapExtractor.
Heightmap extractHeightmap(const TsdfVolume& volume, const Eigen::Isometry3d& T_HW_CW, const HeightmapExtractionOptions& options);

}  // namespace footfall::fusion
