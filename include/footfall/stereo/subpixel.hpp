#pragma once
// Sub-pixel disparity refinement. SGM's parabola fit on integer matching costs is biased
// towards integer disparities ("pixel locking"); on the ground 2 m ahead of a 0.07 m baseline
// at 512 px one pixel of disparity is ~0.2 m of depth, so the bias shows as height stripes of
// several centimetres across the fused map that no amount of averaging from a standing camera
// removes. This refines each disparity by Gauss-Newton on the intensity difference between the
// left window and the right image sampled continuously (bilinear) at the current disparity,
// with zero-mean windows so that a gain/offset between the cameras does not bias it (a
// Lucas-Kanade step restricted to the epipolar line).

#include <opencv2/core.hpp>

namespace footfall::stereo {

struct SubpixelOptions {
  int window_px = 9;             ///< odd square window of the photometric fit
  int iterations = 3;            ///< Gauss-Newton steps
  double max_shift_px = 1.0;     ///< total change allowed from the matcher's disparity
  double min_gradient = 2.0;     ///< RMS horizontal gradient (grey levels/px) a window needs to be refined
  /// Pixels within half a window of a larger jump (or an invalid pixel) in the matcher's
  /// disparity are left as they are; 0 = off.
  double edge_jump_px = 0.0;
};

struct SubpixelStats {
  std::int64_t refined = 0;       ///< pixels whose disparity was refined
  std::int64_t skipped = 0;       ///< valid pixels left as they were (too little texture, or off the image)
  double mean_abs_shift_px = 0.0; ///< over the refined pixels
};

/// In place on a CV_32FC1 disparity of the left image (NaN = invalid), with the rectified 8-bit
/// grey pair it came from. Throws Error(Input) for mismatched sizes or types, Error(Config) for
/// bad options.
SubpixelStats refineDisparity(const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity, const SubpixelOptions& options = {});

}  // namespace footfall::stereo
