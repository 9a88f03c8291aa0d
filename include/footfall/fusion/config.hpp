#pragma once

#include <string>
#include <vector>

#include "footfall/core/config.hpp"

namespace footfall::fusion {

/// Camera tracking (paper Sect. III-A): frame-to-model ICP + dense photometric term, coarse to
/// fine, with the state-estimator motion as a prior.
struct FusionTrackingConfig {
  std::string mode = "fused";  ///< visual | kinematic | fused
  /// The walking loop's stereo perception applies `mode` too; off, it places the camera at the
  /// state estimate. Off by default: tracked, the stereo walks' maps agree with the ground truth
  /// better (p95 2.5x lower on drc-trials and uneven-gaps), but on uniform-blocks, with 30% of
  /// the frames failing the gates, 19 steps at a dead end landed over block edges
  /// (docs/results/walking.md).
  bool closed_loop = false;
  int pyramid_levels = 3;
  /// Gauss-Newton iterations per level, finest first (one entry per level).
  std::vector<double> iterations = {6, 6, 8};
  double image_scale = 0.5;  ///< resolution of the finest tracking level relative to the input
  double max_correspondence_m = 0.06;
  double max_normal_angle_deg = 35.0;
  double icp_sigma_m = 0.01;              ///< point-to-plane residual scale (Huber threshold = 2 sigma)
  /// Each ICP residual's scale also takes the frame's per-pixel depth sigma along the model
  /// normal: s^2 = icp_sigma_m^2 + (sigma_z n_z)^2, so far, noisy points count less (a Kinect's
  /// sigma grows with z^2). Off: every point has icp_sigma_m.
  bool icp_depth_sigma_weighting = false;
  double photometric_weight = 0.1;        ///< relative weight of the photometric term (0 = depth only)
  double photometric_sigma = 0.05;        ///< intensity residual scale (intensity in [0, 1])
  double prior_translation_sigma_m = 0.02;  ///< per-frame std of the state-estimator motion
  double prior_rotation_sigma_deg = 1.0;
  // Failure gates: a frame failing any falls back to the kinematic prediction.
  double max_residual_rms_m = 0.03;
  /// Of the points that land on the model surface (raycast from the last pose), the fraction
  /// that agree with it (distance and normal gates). Points landing where the model has no
  /// surface yet (ground ahead not yet seen in enough frames, far floor past the window) do not
  /// count: over all points this gate failed 40% of a walk's frames.
  double min_inlier_fraction = 0.25;
  double min_model_overlap_fraction = 0.05;  ///< the fraction of the points that land on the model at least
  double min_condition = 1e-5;  ///< smallest / largest eigenvalue of the normalised ICP Hessian
  double max_pose_jump_m = 0.15;
  double max_pose_jump_deg = 10.0;

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

/// Rolling TSDF fusion and camera tracking (paper Sect. III).
struct FusionConfig {
  double voxel_size_m = 0.01;
  std::vector<double> volume_size_m = {4.0, 4.0, 2.0};  ///< x, y, z extent of the rolling window
  double truncation_m = 0.04;          ///< base truncation band; widened by the depth sigma
  double truncation_sigma_scale = 3.0; ///< band = max(truncation_m, scale * sigma_z)
  double max_weight = 64.0;            ///< weight cap so the map can still forget
  /// Inverse-variance weighting: a pixel with this depth sigma adds weight 1 (w = (s_ref / s)^2).
  double weight_reference_sigma_m = 0.01;
  bool carve_free_space = true;  ///< push voxels in front of the surface towards free space
  /// Behind a rim: at a pixel nearer than a neighbour by more than its band (the top of a block
  /// against the floor behind it), the band behind the measured surface is at most this factor
  /// times the pixel's distance to that depth jump (in pixels, times depth / focal length, a
  /// lower bound of the surface's extent towards the rim). A longer band runs past the rim into
  /// the occlusion shadow and fuses a ramp from the rim down to the floor. Never below one voxel.
  /// 0 = off (the default: its walks had feet with normals 2-3 deg off at the tops' edges, and on
  /// quantised low-resolution stereo the matcher's disparity plateaus look like jumps and cost
  /// floor coverage; docs/results/fusion.md).
  double rim_behind_factor = 0.0;
  /// The far side of such a jump may lie up to this many invalid pixels away (stereo depth edges
  /// are masked, stereo_edge_mask_px + stereo_edge_mask_background_px, so a rim's neighbours are
  /// usually invalid); a gap wider than this is no jump.
  int rim_jump_gap_px = 8;
  /// Stereo depth (fuse on stereo sequences): pixels within this many pixels of a depth edge
  /// (a neighbour invalid or more than stereo_edge_jump_px of disparity away) are dropped before
  /// integration; block matching smears the foreground across such edges. 0 = off.
  int stereo_edge_mask_px = 3;
  /// The far (lower-disparity) side of a depth edge is dropped within this many pixels. The
  /// near side is where block matching puts background pixels at the foreground's disparity; the
  /// far side still gets intermediate disparities from the photometric sub-pixel refinement (its
  /// window straddles the edge), which a floor behind a block's rim shows as a ramp.
  int stereo_edge_mask_background_px = 3;
  double stereo_edge_jump_px = 1.0;
  /// Pixels this far apart (in a row or column) whose disparities differ by more than
  /// stereo_edge_span_jump_px are a depth edge too: matching smears an edge into a ramp of
  /// several pixels, each step below stereo_edge_jump_px, which otherwise fuses as a slope from a
  /// rim down into its occlusion shadow (the floor behind a block, the tread below a step).
  /// 0 or 1 = off (the default: with 4 px the fused floor behind rims is far better, but the
  /// dropped pixels were also the evidence of where a top ends, and stereo walks then stepped
  /// off block edges; docs/results/fusion.md).
  int stereo_edge_span_px = 0;
  double stereo_edge_span_jump_px = 1.0;
  double min_depth_m = 0.3;
  double max_depth_m = 6.0;
  int min_observations = 8;            ///< voxels seen fewer times are excluded from outputs
  double min_weight = 1.0;             ///< raycast / heightmap / mesh gate on the voxel weight
  int threads = 2;                     ///< integration and raycast threads
  /// Use the AVX2 kernels of integration and raycast when the CPU has them (chosen at run time;
  /// volume and images are bit for bit the same as with the portable code, which `false` forces).
  bool simd = true;
  /// Window placement: centred this far ahead of the camera (horizontal optical axis) and this far
  /// above it; moved in whole blocks once the target leaves the centre by window_recenter_m.
  double window_ahead_m = 1.5;
  double window_height_offset_m = -0.8;
  double window_recenter_m = 0.25;
  double heightmap_resolution_m = 0.01;
  /// Heightmap: a + to - crossing whose two voxels differ by more than this many voxel sizes is
  /// not a surface but the edge of an occlusion shadow (free space seen over a block's rim above
  /// voxels that were only ever behind that rim); the column search goes on below it. 0 = off.
  double heightmap_max_crossing_step_voxels = 3.0;
  /// A column's top is output only where the measured points of at least this many frames fell
  /// on it (TsdfVolume::columnSeenFrames). The voxels of an occlusion shadow, ground no camera
  /// position saw, take distances from the band behind the rim that hides them and would fuse a
  /// ramp falling from the rim; no measured point ever lands there. 0 = off.
  int heightmap_min_seen_frames = 0;
  FusionTrackingConfig tracking;

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

}  // namespace footfall::fusion
