#include "footfall/fusion/config.hpp"

#include <cmath>

#include "footfall/core/error.hpp"

namespace footfall::fusion {

void FusionTrackingConfig::visitFields(ConfigVisitor& v) {
  v.choice("mode", mode, {"visual", "kinematic", "fused"},
           "visual: ICP + photometric only; kinematic: state estimate only; fused: tracking with the state estimate as prior");
  v.field("closed_loop", closed_loop, "footfall walk's stereo perception tracks the camera by `mode` too (off: at the state estimate)");
  v.field("pyramid_levels", pyramid_levels, "coarse-to-fine levels");
  v.field("iterations", iterations, "Gauss-Newton iterations per level, finest first");
  v.field("image_scale", image_scale, "finest tracking level resolution relative to the input");
  v.field("max_correspondence_m", max_correspondence_m, "ICP association distance gate");
  v.field("max_normal_angle_deg", max_normal_angle_deg, "ICP association normal-angle gate");
  v.field("icp_sigma_m", icp_sigma_m, "point-to-plane residual scale (Huber at 2 sigma)");
  v.field("icp_depth_sigma_weighting", icp_depth_sigma_weighting,
          "scale each ICP residual by the frame's per-pixel depth sigma too (far, noisy points count less)");
  v.field("photometric_weight", photometric_weight, "relative weight of the photometric term (0 disables it)");
  v.field("photometric_sigma", photometric_sigma, "intensity residual scale (intensity in [0, 1])");
  v.field("prior_translation_sigma_m", prior_translation_sigma_m, "per-frame std of the state-estimator translation");
  v.field("prior_rotation_sigma_deg", prior_rotation_sigma_deg, "per-frame std of the state-estimator rotation");
  v.field("max_residual_rms_m", max_residual_rms_m, "failure gate: ICP residual RMS");
  v.field("min_inlier_fraction", min_inlier_fraction, "failure gate: fraction of the points landing on the model that agree with it");
  v.field("min_model_overlap_fraction", min_model_overlap_fraction, "failure gate: fraction of the points that land on the model");
  v.field("min_condition", min_condition, "failure gate: ICP Hessian eigenvalue ratio (visual mode)");
  v.field("max_pose_jump_m", max_pose_jump_m, "failure gate: translation away from the prediction");
  v.field("max_pose_jump_deg", max_pose_jump_deg, "failure gate: rotation away from the prediction");
}

void FusionTrackingConfig::validate() const {
  if (pyramid_levels < 1 || pyramid_levels > 5) fail(ErrorCategory::Config, "fusion.tracking.pyramid_levels must be in [1, 5], got {}", pyramid_levels);
  if (static_cast<int>(iterations.size()) != pyramid_levels)
    fail(ErrorCategory::Config, "fusion.tracking.iterations needs one entry per level ({}), got {}", pyramid_levels, iterations.size());
  for (double it : iterations)
    if (!(it >= 0 && it <= 100 && it == std::floor(it))) fail(ErrorCategory::Config, "fusion.tracking.iterations entries must be integers in [0, 100], got {}", it);
  if (!(image_scale > 0 && image_scale <= 1)) fail(ErrorCategory::Config, "fusion.tracking.image_scale must be in (0, 1], got {}", image_scale);
  if (!(max_correspondence_m > 0)) fail(ErrorCategory::Config, "fusion.tracking.max_correspondence_m must be positive");
  if (!(max_normal_angle_deg > 0 && max_normal_angle_deg <= 90)) fail(ErrorCategory::Config, "fusion.tracking.max_normal_angle_deg must be in (0, 90]");
  if (!(icp_sigma_m > 0)) fail(ErrorCategory::Config, "fusion.tracking.icp_sigma_m must be positive");
  if (!(photometric_weight >= 0)) fail(ErrorCategory::Config, "fusion.tracking.photometric_weight must be >= 0");
  if (!(photometric_sigma > 0)) fail(ErrorCategory::Config, "fusion.tracking.photometric_sigma must be positive");
  if (!(prior_translation_sigma_m > 0) || !(prior_rotation_sigma_deg > 0))
    fail(ErrorCategory::Config, "fusion.tracking prior sigmas must be positive");
  if (!(max_residual_rms_m > 0) || !(min_inlier_fraction >= 0 && min_inlier_fraction < 1) ||
      !(min_model_overlap_fraction >= 0 && min_model_overlap_fraction < 1) || !(min_condition >= 0) ||
      !(max_pose_jump_m > 0) || !(max_pose_jump_deg > 0))
    fail(ErrorCategory::Config, "fusion.tracking failure gates must be positive (min_inlier_fraction, min_model_overlap_fraction in [0, 1))");
}

void FusionConfig::visitFields(ConfigVisitor& v) {
  v.field("voxel_size_m", voxel_size_m, "TSDF voxel edge length");
  v.field("volume_size_m", volume_size_m, "rolling window extent [x, y, z]");
  v.field("truncation_m", truncation_m, "minimum truncation band");
  v.field("truncation_sigma_scale", truncation_sigma_scale, "band widens to this many depth sigmas");
  v.field("max_weight", max_weight, "cap on the accumulated voxel weight");
  v.field("weight_reference_sigma_m", weight_reference_sigma_m, "depth sigma that adds weight 1 (w = (s_ref/s)^2)");
  v.field("carve_free_space", carve_free_space, "erase voxels in front of the observed surface");
  v.field("rim_behind_factor", rim_behind_factor,
          "band behind the surface near a depth jump: at most this times the pixel distance to the jump (x depth / focal); 0 = off");
  v.field("rim_jump_gap_px", rim_jump_gap_px, "rim band limit: a depth jump's far side may lie this many invalid pixels away");
  v.field("stereo_edge_mask_px", stereo_edge_mask_px, "stereo depth: drop pixels this close to a depth edge (0 = off)");
  v.field("stereo_edge_mask_background_px", stereo_edge_mask_background_px, "stereo depth: the far side of a depth edge is dropped only this close to it");
  v.field("stereo_edge_jump_px", stereo_edge_jump_px, "stereo depth: a neighbour this far away in disparity is an edge");
  v.field("stereo_edge_span_px", stereo_edge_span_px, "stereo depth: also compare pixels this far apart (a smeared edge; 0 or 1 = off)");
  v.field("stereo_edge_span_jump_px", stereo_edge_span_jump_px, "stereo depth: pixels stereo_edge_span_px apart this far away in disparity are an edge");
  v.field("min_depth_m", min_depth_m, "depths below this are ignored");
  v.field("max_depth_m", max_depth_m, "depths beyond this are ignored");
  v.field("min_observations", min_observations, "dynamic filter: minimum frames a voxel must be seen in");
  v.field("min_weight", min_weight, "minimum voxel weight for raycast, heightmap and mesh");
  v.field("threads", threads, "integration and raycast threads");
  v.field("simd", simd, "use the AVX2 kernels of integration and raycast where the CPU has them (same results; false: portable code only)");
  v.field("window_ahead_m", window_ahead_m, "window centre ahead of the camera (horizontal)");
  v.field("window_height_offset_m", window_height_offset_m, "window centre height relative to the camera (fuse; the walking loop centres the window on the soles)");
  v.field("window_recenter_m", window_recenter_m, "move the window once its target drifts this far");
  v.field("heightmap_resolution_m", heightmap_resolution_m, "heightmap cell size");
  v.field("heightmap_min_seen_frames", heightmap_min_seen_frames,
          "heightmap: a column's top only where measured points of at least this many frames fell (0 = off)");
  v.field("heightmap_max_crossing_step_voxels", heightmap_max_crossing_step_voxels,
          "a zero crossing with a larger SDF step (in voxels) is an occlusion shadow, not a surface (0 = off)");
  v.section("tracking", tracking, "camera tracking");
}

void FusionConfig::validate() const {
  if (!(voxel_size_m > 0 && voxel_size_m < 1)) fail(ErrorCategory::Config, "fusion.voxel_size_m must be in (0, 1) m, got {}", voxel_size_m);
  if (volume_size_m.size() != 3) fail(ErrorCategory::Config, "fusion.volume_size_m must have 3 entries, got {}", volume_size_m.size());
  for (double s : volume_size_m)
    if (!(s >= voxel_size_m)) fail(ErrorCategory::Config, "fusion.volume_size_m entries must be >= voxel_size_m, got {}", s);
  const double voxels = volume_size_m[0] * volume_size_m[1] * volume_size_m[2] / (voxel_size_m * voxel_size_m * voxel_size_m);
  if (voxels > 1.2e8)
    fail(ErrorCategory::Config, "fusion volume of {:.0f} M voxels is too large (at most 120 M; raise voxel_size_m or shrink volume_size_m)", voxels / 1e6);
  if (!(truncation_m > voxel_size_m)) fail(ErrorCategory::Config, "fusion.truncation_m ({}) must exceed voxel_size_m ({})", truncation_m, voxel_size_m);
  if (!(truncation_sigma_scale >= 0)) fail(ErrorCategory::Config, "fusion.truncation_sigma_scale must be >= 0");
  if (!(rim_behind_factor >= 0) || !std::isfinite(rim_behind_factor)) fail(ErrorCategory::Config, "fusion.rim_behind_factor must be >= 0");
  if (!(max_weight > 0 && max_weight <= 255)) fail(ErrorCategory::Config, "fusion.max_weight must be in (0, 255], got {}", max_weight);
  if (!(weight_reference_sigma_m > 0)) fail(ErrorCategory::Config, "fusion.weight_reference_sigma_m must be positive");
  if (rim_jump_gap_px < 0 || rim_jump_gap_px > 64) fail(ErrorCategory::Config, "fusion.rim_jump_gap_px must be in [0, 64], got {}", rim_jump_gap_px);
  if (stereo_edge_mask_px < 0 || stereo_edge_mask_px > 32) fail(ErrorCategory::Config, "fusion.stereo_edge_mask_px must be in [0, 32], got {}", stereo_edge_mask_px);
  if (stereo_edge_mask_background_px < 0 || stereo_edge_mask_background_px > 32)
    fail(ErrorCategory::Config, "fusion.stereo_edge_mask_background_px must be in [0, 32], got {}", stereo_edge_mask_background_px);
  if (!(stereo_edge_jump_px > 0)) fail(ErrorCategory::Config, "fusion.stereo_edge_jump_px must be positive");
  if (stereo_edge_span_px < 0 || stereo_edge_span_px > 32)
    fail(ErrorCategory::Config, "fusion.stereo_edge_span_px must be in [0, 32] (0 or 1 = off), got {}", stereo_edge_span_px);
  if (!(stereo_edge_span_jump_px > 0) || !std::isfinite(stereo_edge_span_jump_px))
    fail(ErrorCategory::Config, "fusion.stereo_edge_span_jump_px must be positive, got {}", stereo_edge_span_jump_px);
  if (!(min_depth_m >= 0 && max_depth_m > min_depth_m)) fail(ErrorCategory::Config, "fusion.min_depth_m / max_depth_m must satisfy 0 <= min < max");
  if (min_observations < 0 || min_observations > 65535) fail(ErrorCategory::Config, "fusion.min_observations must be in [0, 65535]");
  if (!(min_weight >= 0)) fail(ErrorCategory::Config, "fusion.min_weight must be >= 0");
  if (threads < 1 || threads > 64) fail(ErrorCategory::Config, "fusion.threads must be in [1, 64], got {}", threads);
  if (!(window_ahead_m >= 0) || !std::isfinite(window_height_offset_m) || !(window_recenter_m >= 0))
    fail(ErrorCategory::Config, "fusion window placement fields must be finite (ahead and recenter >= 0)");
  if (!(heightmap_resolution_m > 0)) fail(ErrorCategory::Config, "fusion.heightmap_resolution_m must be positive");
  if (heightmap_min_seen_frames < 0) fail(ErrorCategory::Config, "fusion.heightmap_min_seen_frames must be >= 0 (0 = off), got {}", heightmap_min_seen_frames);
  if (!(heightmap_max_crossing_step_voxels >= 0) || !std::isfinite(heightmap_max_crossing_step_voxels))
    fail(ErrorCategory::Config, "fusion.heightmap_max_crossing_step_voxels must be >= 0 (0 = off), got {}", heightmap_max_crossing_step_voxels);
  tracking.validate();
}

}  // namespace footfall::fusion
