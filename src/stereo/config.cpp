#include "footfall/stereo/config.hpp"

#include <cmath>

#include "footfall/core/error.hpp"

namespace footfall::stereo {

void StereoConfig::visitFields(ConfigVisitor& v) {
  v.choice("matcher", matcher, {"sgbm", "bm"}, "disparity backend");
  v.choice("sgbm_mode", sgbm_mode, {"sgbm", "hh", "sgbm_3way", "hh4"}, "OpenCV SGBM variant");
  v.field("min_disparity_px", min_disparity_px, "smallest disparity searched");
  v.field("num_disparities_px", num_disparities_px, "disparity search range (multiple of 16)");
  v.field("block_size_px", block_size_px, "matching window (odd)");
  v.field("p1", p1, "SGM penalty for disparity changes of 1 (0 = 8*block^2)");
  v.field("p2", p2, "SGM penalty for larger disparity changes (0 = 32*block^2)");
  v.field("uniqueness_ratio_pct", uniqueness_ratio_pct, "best match must beat the second by this margin");
  v.field("disp12_max_diff_px", disp12_max_diff_px, "left-right consistency tolerance (< 0 disables)");
  v.field("pre_filter_cap", pre_filter_cap, "clip of the prefiltered image derivative");
  v.field("speckle_min_area_px", speckle_min_area_px, "remove disparity components smaller than this (0 = scale with image)");
  v.field("speckle_max_diff_px", speckle_max_diff_px, "disparity step that separates components");
  v.field("disparity_sigma_px", disparity_sigma_px, "disparity noise for the depth error model");
  v.field("min_depth_m", min_depth_m, "nearest depth kept");
  v.field("max_depth_m", max_depth_m, "farthest depth kept");
}

void StereoConfig::validate() const {
  if (num_disparities_px <= 0 || num_disparities_px % 16 != 0)
    fail(ErrorCategory::Config, "stereo.num_disparities_px must be a positive multiple of 16, got {}", num_disparities_px);
  if (block_size_px < 1 || block_size_px % 2 == 0)
    fail(ErrorCategory::Config, "stereo.block_size_px must be odd and >= 1, got {}", block_size_px);
  if (p1 < 0 || p2 < 0 || (p1 > 0 && p2 > 0 && p2 <= p1))
    fail(ErrorCategory::Config, "stereo: need 0 <= p1 < p2 (or 0 for automatic), got p1={} p2={}", p1, p2);
  if (uniqueness_ratio_pct < 0 || uniqueness_ratio_pct > 100)
    fail(ErrorCategory::Config, "stereo.uniqueness_ratio_pct must be in [0, 100], got {}", uniqueness_ratio_pct);
  if (speckle_min_area_px < 0) fail(ErrorCategory::Config, "stereo.speckle_min_area_px must be >= 0, got {}", speckle_min_area_px);
  if (!(speckle_max_diff_px > 0)) fail(ErrorCategory::Config, "stereo.speckle_max_diff_px must be positive");
  if (!(disparity_sigma_px > 0)) fail(ErrorCategory::Config, "stereo.disparity_sigma_px must be positive");
  if (!(min_depth_m > 0 && min_depth_m < max_depth_m))
    fail(ErrorCategory::Config, "stereo: need 0 < min_depth_m < max_depth_m, got {} / {}", min_depth_m, max_depth_m);
}

}  // namespace footfall::stereo
