#include "footfall/stereo/config.hpp"

#include <algorithm>
#include <cmath>

#include "footfall/core/error.hpp"

namespace footfall::stereo {

int StereoConfig::speckleMinAreaPx(int width, int height) const {
  if (speckle_min_area_px > 0) return speckle_min_area_px;
  return std::max(1, static_cast<int>(std::lround(speckle_area_fraction * static_cast<double>(width) * static_cast<double>(height))));
}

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
  v.field("bm_texture_threshold", bm_texture_threshold, "StereoBM: minimum texture to accept a match");
  v.field("speckle_filter", speckle_filter, "remove small connected disparity components (paper Sect. III-A)");
  v.field("speckle_min_area_px", speckle_min_area_px, "remove disparity components smaller than this (0 = area fraction)");
  v.field("speckle_area_fraction", speckle_area_fraction, "speckle threshold as a fraction of the image area");
  v.field("speckle_max_diff_px", speckle_max_diff_px, "disparity step that separates components");
  v.field("subpixel_refinement", subpixel_refinement, "refine disparities photometrically (removes pixel locking)");
  v.field("subpixel_window_px", subpixel_window_px, "window of the sub-pixel refinement (odd)");
  v.field("subpixel_iterations", subpixel_iterations, "Gauss-Newton steps of the sub-pixel refinement");
  v.field("subpixel_edge_jump_px", subpixel_edge_jump_px, "no refinement within half a window of a larger disparity jump (0 = off)");
  v.field("disparity_sigma_px", disparity_sigma_px, "disparity noise for the depth error model");
  v.field("min_depth_m", min_depth_m, "nearest depth kept");
  v.field("max_depth_m", max_depth_m, "farthest depth kept");
}

void StereoConfig::validate() const {
  if (num_disparities_px <= 0 || num_disparities_px % 16 != 0)
    fail(ErrorCategory::Config, "stereo.num_disparities_px must be a positive multiple of 16, got {}", num_disparities_px);
  if (block_size_px < 1 || block_size_px % 2 == 0)
    fail(ErrorCategory::Config, "stereo.block_size_px must be odd and >= 1, got {}", block_size_px);
  if (matcher == "bm" && (block_size_px < 5 || block_size_px > 255))
    fail(ErrorCategory::Config, "stereo.block_size_px must be in [5, 255] for the bm matcher, got {}", block_size_px);
  if (block_size_px > 51) fail(ErrorCategory::Config, "stereo.block_size_px must be <= 51, got {}", block_size_px);
  if (p1 < 0 || p2 < 0 || (p1 > 0 && p2 > 0 && p2 <= p1))
    fail(ErrorCategory::Config, "stereo: need 0 <= p1 < p2 (or 0 for automatic), got p1={} p2={}", p1, p2);
  if (uniqueness_ratio_pct < 0 || uniqueness_ratio_pct > 100)
    fail(ErrorCategory::Config, "stereo.uniqueness_ratio_pct must be in [0, 100], got {}", uniqueness_ratio_pct);
  if (pre_filter_cap < 1 || pre_filter_cap > 63)
    fail(ErrorCategory::Config, "stereo.pre_filter_cap must be in [1, 63], got {}", pre_filter_cap);
  if (bm_texture_threshold < 0) fail(ErrorCategory::Config, "stereo.bm_texture_threshold must be >= 0");
  if (speckle_min_area_px < 0) fail(ErrorCategory::Config, "stereo.speckle_min_area_px must be >= 0, got {}", speckle_min_area_px);
  if (!(speckle_area_fraction > 0 && speckle_area_fraction < 0.5))
    fail(ErrorCategory::Config, "stereo.speckle_area_fraction must be in (0, 0.5), got {}", speckle_area_fraction);
  if (!(speckle_max_diff_px > 0)) fail(ErrorCategory::Config, "stereo.speckle_max_diff_px must be positive");
  if (subpixel_window_px < 3 || subpixel_window_px % 2 == 0 || subpixel_window_px > 31)
    fail(ErrorCategory::Config, "stereo.subpixel_window_px must be odd and in [3, 31], got {}", subpixel_window_px);
  if (!(subpixel_edge_jump_px >= 0) || !std::isfinite(subpixel_edge_jump_px))
    fail(ErrorCategory::Config, "stereo.subpixel_edge_jump_px must be >= 0 (0 = off), got {}", subpixel_edge_jump_px);
  if (subpixel_iterations < 1 || subpixel_iterations > 20)
    fail(ErrorCategory::Config, "stereo.subpixel_iterations must be in [1, 20], got {}", subpixel_iterations);
  if (!(disparity_sigma_px > 0)) fail(ErrorCategory::Config, "stereo.disparity_sigma_px must be positive");
  if (!(min_depth_m > 0 && min_depth_m < max_depth_m))
    fail(ErrorCategory::Config, "stereo: need 0 < min_depth_m < max_depth_m, got {} / {}", min_depth_m, max_depth_m);
}

}  // namespace footfall::stereo
