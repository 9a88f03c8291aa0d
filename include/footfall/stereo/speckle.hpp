#pragma once
// The paper's disparity pre-filter (Sect. III-A): the disparity image is split into connected
// components (4-neighbours whose disparities differ by at most max_diff_px) and components
// smaller than min_area_px are invalidated. Small, isolated patches are almost always
// mismatches (repetitive texture, occlusion borders, sky); real surfaces form large regions.

#include <cstdint>

#include <opencv2/core.hpp>

namespace footfall::stereo {

struct SpeckleStats {
  std::int64_t components = 0;          ///< connected components of valid pixels
  std::int64_t removed_components = 0;
  std::int64_t removed_pixels = 0;
  std::int64_t valid_before = 0;
  std::int64_t valid_after = 0;
};

/// In place on a CV_32FC1 disparity image with NaN = invalid. Throws Error(Input) for another
/// type or min_area_px < 1 / max_diff_px <= 0.
SpeckleStats removeSpeckles(cv::Mat& disparity, int min_area_px, double max_diff_px);

/// Label image of the same connectivity (CV_32SC1, 0 = invalid, labels 1..N) and component
/// sizes (index = label). Exposed for tests and diagnostics.
cv::Mat labelDisparityComponents(const cv::Mat& disparity, double max_diff_px, std::vector<std::int64_t>* sizes = nullptr);

}  // namespace footfall::stereo
