#pragma once

#include <string>

#include "footfall/core/config.hpp"

namespace footfall::stereo {

/// Stereo matching and filtering (DESIGN.md §1, paper Sect. III-A).
struct StereoConfig {
  std::string matcher = "sgbm";          ///< OpenCV StereoSGBM or StereoBM
  std::string sgbm_mode = "sgbm_3way";   ///< OpenCV SGBM variant
  int min_disparity_px = 0;
  int num_disparities_px = 64;           ///< search range; multiple of 16
  int block_size_px = 5;                 ///< odd
  int p1 = 0;                            ///< SGM small-change penalty; 0 = 8 * block_size^2
  int p2 = 0;                            ///< SGM large-change penalty; 0 = 32 * block_size^2
  int uniqueness_ratio_pct = 10;
  int disp12_max_diff_px = 1;            ///< left-right check; < 0 disables it
  int pre_filter_cap = 63;
  int bm_texture_threshold = 10;         ///< StereoBM: minimum local texture to accept a match
  /// Speckle pre-filter (paper Sect. III-A): connected components of the disparity image
  /// smaller than a threshold are removed.
  bool speckle_filter = true;
  /// Absolute threshold in pixels; 0 = speckle_area_fraction * image area.
  int speckle_min_area_px = 0;
  /// Threshold as a fraction of the image area, so that it scales with resolution (the paper
  /// removed components below thousands of pixels at 1 MP).
  double speckle_area_fraction = 0.002;
  double speckle_max_diff_px = 1.0;      ///< neighbours closer than this in disparity connect
  /// Sub-pixel refinement of the matcher's disparities (subpixel.hpp): removes the pixel-locking
  /// bias of SGM's parabola fit, which a standing camera cannot average away.
  bool subpixel_refinement = true;
  int subpixel_window_px = 9;
  int subpixel_iterations = 3;
  /// Pixels within half a window of a jump of more than this in the matcher's disparity keep the
  /// matcher's value (the window would straddle the edge and pull the far side towards the
  /// foreground). 0 = refine everywhere, the default: at 1 px the fused maps barely changed and
  /// stereo walks of random courses got worse (docs/results/fusion.md).
  double subpixel_edge_jump_px = 0.0;
  /// Matching noise in sigma_z = z^2 sigma_d / (f B). 0.17 px: measured for the default matcher
  /// on the simulator's rendered pairs (tests/stereo/test_sim_depth_model.cpp, 1-3.5 m).
  double disparity_sigma_px = 0.17;
  double min_depth_m = 0.3;
  double max_depth_m = 5.0;

  /// Speckle threshold for an image of this size (speckle_min_area_px, else the area fraction).
  int speckleMinAreaPx(int width, int height) const;

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

}  // namespace footfall::stereo
