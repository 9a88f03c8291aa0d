#pragma once

#include "footfall/core/angles.hpp"
#include "footfall/core/config.hpp"

namespace footfall::terrain {

/// Foothold refinement (foothold.hpp): a planned step takes the height and normal of the map
/// under its contact patch where that patch is known, smooth and close to the region's plane.
struct FootholdFitOptions {
  /// Used by the walking loop on every accepted plan. Off by default: on random 13 it removed all
  /// 5 unsafe steps, on uneven-gaps the patch fits of its fused tops were worse than the region
  /// planes (6 more steps over 2 deg), docs/results/walking.md.
  bool enabled = false;
  double min_known_fraction = 0.8;  ///< of the cells under the contact patch
  double max_residual_m = 0.006;    ///< RMS of the local fit; rougher ground keeps the region's plane
  double max_tilt_change_deg = 6.0; ///< a local plane further than this from the region's is not trusted
  double max_height_change_m = 0.02;///< nor one this far above or below the planned height

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

/// Segmentation of the heightmap into safe convex regions (paper Sect. II-A, Algorithm 2).
struct TerrainConfig {
  // Per-cell surface analysis and gating.
  double normal_radius_m = 0.05;       ///< neighbourhood of the local plane fit (paper: ~5 cm)
  double max_slope_deg = 25.0;         ///< keeps the ~15 deg tilted cinder blocks steppable
  double max_fit_residual_m = 0.01;    ///< plane fit RMS above this = not planar (local fits and segments)
  bool remove_ground = false;          ///< drop the floor plane (the paper did)
  double ground_height_m = 0.0;        ///< floor level in the map frame (humanoid frame: 0)
  double ground_tolerance_m = 0.02;    ///< near-horizontal segments this close to it are floor
  int min_observations = 8;            ///< cells seen fewer times are not steppable
  double max_height_variance_m2 = 4e-4;///< (2 cm)^2

  // Clustering into connected planar segments.
  double max_normal_difference_deg = 1.5;  ///< cells whose normal is further from the segment's plane start another segment (exact cells)
  /// Fused cells widen the normal tolerance by atan(2 sigma / normal_radius_m) up to this.
  double noisy_normal_difference_cap_deg = 10.0;
  /// Neighbouring segments merge into one only when their planes agree this closely: the merged
  /// plane then stays within about this of every face it covers (regions: 1 deg of ground truth).
  double merge_normal_difference_deg = 1.0;
  double max_plane_distance_m = 0.004;     ///< cells further than this (+2 sigma) from the segment's plane start another
  /// Cells with variance exactly 0 (ground truth) join a segment only this close to its plane
  /// (+ half a cell times the plane's slope, for rasters resampled by nearest cell).
  double exact_plane_distance_m = 0.0003;
  double max_height_step_m = 0.015;        ///< neighbouring cells further apart in height split
  double grow_tolerance_m = 0.004;         ///< edge cells join a segment within this of its plane (+2 sigma)
  double min_segment_area_m2 = 0.02;       ///< smaller segments are dropped before region search
  /// A segment is cut along grid rows or columns where a slab or side of it and the rest have
  /// planes whose normals differ by this much (faces of different tilt joined within the
  /// growth's tolerances; see segment_split.hpp), so a foot is commanded within ~0.5 deg of its
  /// face instead of up to 3 deg off. 0 = off, the default: 1.5 gives random courses' tilted
  /// tops their own planes, but the drc-trials stereo walk then ends at a marginal step-down
  /// (docs/results/segmentation.md, 2026-12-20, night).
  double split_normal_difference_deg = 0.0;
  double split_min_residual_reduction = 0.15;  ///< fraction of the segment's squared residual a cut must remove

  // Convex inner regions and foot shrinkage.
  double min_region_area_m2 = 0.02;    ///< smaller regions are dropped
  /// Regions keep the contact patch this far from neighbouring terrain that rises above the
  /// segment's plane (a step up, a higher tilted block): the sole is larger than the contact
  /// patch by about this much on each side, and a foot displaced by the state estimate's drift
  /// since the map was taken (about 1 cm per step) would otherwise rest on the higher neighbour.
  double step_up_margin_m = 0.01;
  double step_up_height_m = 0.01;      ///< a neighbour this far (+2 sigma) above the plane is a step up
  int max_regions_per_segment = 6;     ///< convex pieces covering one non-convex segment
  double min_new_coverage = 0.15;      ///< a further piece must add this fraction of its foot-centre area...
  /// ...or this much new foot-centre area (0: off): on a large floor the piece that reaches a
  /// strip the first one left out (at a block's foot, behind a step down) is mostly overlap. Off
  /// by default: at 0.03 m^2 the stereo walks of uneven-gaps and uniform-blocks both went
  /// worse (4.25 m instead of 6.71 m; stuck at 5.47 m instead of completed), see
  /// docs/results/walking.md.
  double min_new_area_m2 = 0.0;
  double yaw_half_range_rad = kPi / 8; ///< each region's yaw interval is centre +- this
  /// A region too narrow for the foot over the full interval is offered for halved intervals
  /// about the same direction, down to centre +- this (a 15 deg tilted 0.2 m block in a fused
  /// map keeps about 0.14 m of its width: the foot fits only within a few degrees of its axis).
  double min_yaw_half_range_rad = kPi / 64;
  double course_heading_rad = 0.0;     ///< walking direction; every region also gets heading +- half range
  double yaw_merge_rad = 0.02;         ///< dominant direction this close to the heading: one interval only

  FootholdFitOptions foothold;

  int threads = 2;  ///< worker threads (row bands of the surface analysis, segments); results do not depend on it

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

}  // namespace footfall::terrain
