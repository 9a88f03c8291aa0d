#pragma once
// Heightmap -> safe convex footstep regions (paper Sect. II-A, Algorithm 2):
//   1. gate cells (known height, enough observations, low variance);
//   2. local plane fit over ~5 cm around each cell (normal + RMS residual), slope filter;
//   3. cluster planar cells into connected segments (height continuity and normal similarity),
//      then grow each segment over the edge cells that lie on its plane;
//   4. plane fit per segment with residual check, optional floor removal, small segments dropped;
//      a segment whose faces differ in tilt is cut into them (segment_split.hpp);
//   5. convex regions per segment (inner regions, or the paper's convex hull as a baseline);
//   6. foot shrinkage into half-spaces in (x, y, yaw) for each region's yaw interval.

#include <vector>

#include <Eigen/Core>

#include "footfall/core/heightmap.hpp"
#include "footfall/core/plane.hpp"
#include "footfall/core/region.hpp"
#include "footfall/core/robot.hpp"
#include "footfall/terrain/config.hpp"

namespace footfall::terrain {

/// Per-cell result of the local plane fits.
struct SurfaceAnalysis {
  GridLayer normal_x, normal_y, normal_z;  ///< NaN where no fit
  GridLayer residual_m;                    ///< RMS distance of the window's cells to the local plane
  GridLayer slope_x, slope_y;              ///< dz/dx, dz/dy of the local plane
  /// 1 where the cell passed the observation/variance gate.
  Eigen::Matrix<unsigned char, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> gated;
  /// 1 where gated, fitted, planar (residual) and not too steep: seed cells for clustering.
  Eigen::Matrix<unsigned char, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> planar;
};

/// Gating and local plane fits (steps 1-2). Box window of half size round(radius / resolution).
SurfaceAnalysis analyzeSurface(const Heightmap& map, const TerrainConfig& config);

struct Segment {
  int id = 0;
  std::vector<Eigen::Vector2i> cells;  ///< (row, col)
  PlaneFit fit;                        ///< plane of the segment, oriented up
  double area_m2 = 0.0;                ///< cells x cell area
  double mean_observations = 0.0;
  double dominant_direction_rad = 0.0;
};

enum class RegionShape {
  Inner,       ///< convex regions inside the segment (default)
  ConvexHull,  ///< one convex hull per segment, as in the paper's code lineage (baseline)
};

/// Wall time of the pipeline's stages (for profiling the per-footstep replan).
struct SegmentationTimings {
  double surface_ms = 0.0;   ///< gating and local plane fits (steps 1-2)
  double cluster_ms = 0.0;   ///< clustering and growth (step 3)
  double segments_ms = 0.0;  ///< segment planes, floor removal (step 4)
  double regions_ms = 0.0;   ///< convex regions and foot shrinkage (steps 5-6)
  double total_ms = 0.0;
};

struct SegmentationResult {
  RegionSet regions;
  std::vector<Segment> segments;
  std::vector<int> region_segment;  ///< segment index of each region
  GridCountLayer labels;            ///< segment index per cell, -1 = none
  SurfaceAnalysis surface;
  SegmentationTimings timings;
};

/// The whole pipeline. An empty, all-unknown or too small map gives an empty region set (with a
/// warning on the log), never an error; an inconsistent map (layer sizes) throws Error(Input).
SegmentationResult segmentTerrain(const Heightmap& map, const TerrainConfig& config, const FootConfig& foot,
                                  RegionShape shape = RegionShape::Inner);

/// The foot's contact patch centred at its reference point, length along x.
ConvexPolygon2 contactPatch(const FootConfig& foot);

}  // namespace footfall::terrain
