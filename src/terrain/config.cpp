#include "footfall/terrain/config.hpp"

#include <cmath>

#include "footfall/core/error.hpp"

namespace footfall::terrain {

void FootholdFitOptions::visitFields(ConfigVisitor& v) {
  v.field("enabled", enabled, "walking loop: command each planned foot's height and normal from the map under its contact patch");
  v.field("min_known_fraction", min_known_fraction, "known fraction of the cells under the contact patch needed for a local fit");
  v.field("max_residual_m", max_residual_m, "local fits rougher than this (RMS) keep the region's plane");
  v.field("max_tilt_change_deg", max_tilt_change_deg, "local planes further than this from the region's plane are not used");
  v.field("max_height_change_m", max_height_change_m, "nor those further than this from the planned height");
}

void FootholdFitOptions::validate() const {
  if (!(min_known_fraction > 0 && min_known_fraction <= 1))
    fail(ErrorCategory::Config, "terrain.foothold.min_known_fraction must be in (0, 1], got {}", min_known_fraction);
  if (!(max_residual_m > 0)) fail(ErrorCategory::Config, "terrain.foothold.max_residual_m must be positive, got {}", max_residual_m);
  if (!(max_tilt_change_deg >= 0 && max_tilt_change_deg < 90))
    fail(ErrorCategory::Config, "terrain.foothold.max_tilt_change_deg must be in [0, 90), got {}", max_tilt_change_deg);
  if (!(max_height_change_m >= 0)) fail(ErrorCategory::Config, "terrain.foothold.max_height_change_m must be >= 0, got {}", max_height_change_m);
}

void TerrainConfig::visitFields(ConfigVisitor& v) {
  v.field("normal_radius_m", normal_radius_m, "radius of the local plane fit for normals");
  v.field("max_slope_deg", max_slope_deg, "steepest steppable surface");
  v.field("max_fit_residual_m", max_fit_residual_m, "plane fit RMS above this is not planar (local fits and segments)");
  v.field("remove_ground", remove_ground, "remove the dominant floor plane");
  v.field("ground_height_m", ground_height_m, "floor level in the map frame");
  v.field("ground_tolerance_m", ground_tolerance_m, "near-horizontal segments within this height of the floor are floor");
  v.field("min_observations", min_observations, "cells with fewer observations are not steppable");
  v.field("max_height_variance_m2", max_height_variance_m2, "cells with larger height variance are not steppable");
  v.field("max_normal_difference_deg", max_normal_difference_deg, "cells whose local normal is further than this from the segment's plane start another segment");
  v.field("merge_normal_difference_deg", merge_normal_difference_deg, "neighbouring segments whose planes agree within this merge into one");
  v.field("noisy_normal_difference_cap_deg", noisy_normal_difference_cap_deg, "cells with a height variance widen the normal tolerance by atan(2 sigma / normal radius), up to this");
  v.field("max_plane_distance_m", max_plane_distance_m, "cells further than this (+2 sigma) from the segment's plane start another segment");
  v.field("exact_plane_distance_m", exact_plane_distance_m, "cells with variance exactly 0 (ground truth) join a segment only within this of its plane");
  v.field("max_height_step_m", max_height_step_m, "neighbouring cells further apart in height belong to different segments");
  v.field("grow_tolerance_m", grow_tolerance_m, "edge cells join a segment when within this (+2 sigma) of its plane");
  v.field("min_segment_area_m2", min_segment_area_m2, "drop planar segments smaller than this");
  v.field("split_normal_difference_deg", split_normal_difference_deg,
          "cut a segment where its two sides' planes differ in normal by this much (0 = never)");
  v.field("split_min_residual_reduction", split_min_residual_reduction,
          "a cut must remove this fraction of the segment's squared plane residual");
  v.field("min_region_area_m2", min_region_area_m2, "drop regions smaller than this");
  v.field("step_up_margin_m", step_up_margin_m, "regions keep the contact patch this far from terrain rising above the segment's plane");
  v.field("step_up_height_m", step_up_height_m, "a neighbouring cell this far (+2 sigma) above the segment's plane is a step up");
  v.field("max_regions_per_segment", max_regions_per_segment, "most convex regions covering one segment");
  v.field("min_new_coverage", min_new_coverage, "a further region must add this fraction of its foot-centre area as new area...");
  v.field("min_new_area_m2", min_new_area_m2, "...or at least this much new foot-centre area (0: off)");
  v.field("yaw_half_range_rad", yaw_half_range_rad, "half width of each region's yaw interval");
  v.field("course_heading_rad", course_heading_rad, "walking direction; each region also gets an interval around it");
  v.field("min_yaw_half_range_rad", min_yaw_half_range_rad, "narrowest yaw interval (half width) a region too narrow for the full interval is offered with");
  v.field("yaw_merge_rad", yaw_merge_rad, "dominant direction this close to the heading gives a single interval");
  v.field("threads", threads, "worker threads of the segmentation (results do not depend on it)");
  v.section("foothold", foothold, "foothold refinement of planned steps from the map under the contact patch");
}

void TerrainConfig::validate() const {
  if (!(normal_radius_m > 0)) fail(ErrorCategory::Config, "terrain.normal_radius_m must be positive, got {}", normal_radius_m);
  if (!(max_slope_deg > 0 && max_slope_deg < 90))
    fail(ErrorCategory::Config, "terrain.max_slope_deg must be in (0, 90), got {}", max_slope_deg);
  if (!(max_fit_residual_m > 0)) fail(ErrorCategory::Config, "terrain.max_fit_residual_m must be positive");
  if (!std::isfinite(ground_height_m)) fail(ErrorCategory::Config, "terrain.ground_height_m must be finite");
  if (!(ground_tolerance_m > 0)) fail(ErrorCategory::Config, "terrain.ground_tolerance_m must be positive");
  if (min_observations < 0) fail(ErrorCategory::Config, "terrain.min_observations must be >= 0");
  if (!(max_height_variance_m2 > 0)) fail(ErrorCategory::Config, "terrain.max_height_variance_m2 must be positive");
  if (!(merge_normal_difference_deg >= 0 && merge_normal_difference_deg < 90))
    fail(ErrorCategory::Config, "terrain.merge_normal_difference_deg must be in [0, 90), got {}", merge_normal_difference_deg);
  if (!(max_normal_difference_deg > 0 && max_normal_difference_deg < 90))
    fail(ErrorCategory::Config, "terrain.max_normal_difference_deg must be in (0, 90), got {}", max_normal_difference_deg);
  if (!(noisy_normal_difference_cap_deg > 0 && noisy_normal_difference_cap_deg < 90))
    fail(ErrorCategory::Config, "terrain.noisy_normal_difference_cap_deg must be in (0, 90), got {}", noisy_normal_difference_cap_deg);
  if (!(max_plane_distance_m > 0)) fail(ErrorCategory::Config, "terrain.max_plane_distance_m must be positive, got {}", max_plane_distance_m);
  if (!(exact_plane_distance_m > 0)) fail(ErrorCategory::Config, "terrain.exact_plane_distance_m must be positive, got {}", exact_plane_distance_m);
  if (!(max_height_step_m > 0)) fail(ErrorCategory::Config, "terrain.max_height_step_m must be positive");
  if (!(grow_tolerance_m >= 0)) fail(ErrorCategory::Config, "terrain.grow_tolerance_m must be >= 0");
  if (!(min_segment_area_m2 >= 0)) fail(ErrorCategory::Config, "terrain.min_segment_area_m2 must be >= 0");
  if (!(split_normal_difference_deg >= 0 && split_normal_difference_deg < 90))
    fail(ErrorCategory::Config, "terrain.split_normal_difference_deg must be in [0, 90), got {}", split_normal_difference_deg);
  if (!(split_min_residual_reduction >= 0 && split_min_residual_reduction <= 1))
    fail(ErrorCategory::Config, "terrain.split_min_residual_reduction must be in [0, 1], got {}", split_min_residual_reduction);
  if (!(min_region_area_m2 >= 0)) fail(ErrorCategory::Config, "terrain.min_region_area_m2 must be >= 0");
  if (!(step_up_margin_m >= 0)) fail(ErrorCategory::Config, "terrain.step_up_margin_m must be >= 0, got {}", step_up_margin_m);
  if (!(step_up_height_m > 0)) fail(ErrorCategory::Config, "terrain.step_up_height_m must be positive, got {}", step_up_height_m);
  if (max_regions_per_segment < 1) fail(ErrorCategory::Config, "terrain.max_regions_per_segment must be >= 1");
  if (!(min_new_coverage >= 0 && min_new_coverage <= 1))
    fail(ErrorCategory::Config, "terrain.min_new_coverage must be in [0, 1]");
  if (!(min_new_area_m2 >= 0)) fail(ErrorCategory::Config, "terrain.min_new_area_m2 must be >= 0");
  if (!(yaw_half_range_rad >= 0 && yaw_half_range_rad < kPi / 2))
    fail(ErrorCategory::Config, "terrain.yaw_half_range_rad must be in [0, pi/2), got {}", yaw_half_range_rad);
  if (!std::isfinite(course_heading_rad)) fail(ErrorCategory::Config, "terrain.course_heading_rad must be finite");
  if (threads < 1 || threads > 64) fail(ErrorCategory::Config, "terrain.threads must be in [1, 64], got {}", threads);
  if (!(min_yaw_half_range_rad > 0 && min_yaw_half_range_rad <= yaw_half_range_rad))
    fail(ErrorCategory::Config, "terrain.min_yaw_half_range_rad must be in (0, yaw_half_range_rad], got {}", min_yaw_half_range_rad);
  if (!(yaw_merge_rad >= 0)) fail(ErrorCategory::Config, "terrain.yaw_merge_rad must be >= 0");
  foothold.validate();
}

}  // namespace footfall::terrain
