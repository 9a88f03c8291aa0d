#pragma once
// Disparity accuracy against ground truth, Middlebury (MiddEval3) style, and depth error
// against the stereo error model per range bin.

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "footfall/core/camera.hpp"
#include "footfall/core/json.hpp"

namespace footfall::stereo {

/// Over the pixels with known ground truth in a region. Percentages are in 0-100.
struct DisparityErrorStats {
  std::int64_t num_pixels = 0;  ///< pixels with known ground truth in the region
  double bad_0_5 = 0, bad_1 = 0, bad_2 = 0, bad_4 = 0;  ///< % of pixels with a valid estimate off by more than t
  double invalid = 0;           ///< % of pixels without an estimate
  double total_bad_2 = 0;       ///< bad_2 + invalid
  double avg_err = 0;           ///< mean |error| over valid estimates, px
  double rms_err = 0;           ///< RMS error over valid estimates, px
};

struct DisparityEvaluation {
  DisparityErrorStats all;
  DisparityErrorStats nonocc;  ///< non-occluded pixels (mask == 255); equals `all` without a mask
};

/// `disparity`, `gt`: CV_32FC1 in pixels at the same size. Unknown GT: non-finite or <= 0.
/// Invalid estimate: non-finite or <= 0. `mask` (optional, CV_8UC1): 255 = non-occluded,
/// 128 = occluded, 0 = unknown (excluded from both regions). Throws Error(Input) on size/type
/// mismatch or when no pixel has ground truth.
DisparityEvaluation evaluateDisparity(const cv::Mat& disparity, const cv::Mat& gt, const cv::Mat& mask = cv::Mat());

Json toJson(const DisparityErrorStats& s);
Json toJson(const DisparityEvaluation& e);

/// Empirical depth error per range bin against the model sigma_z = z^2 sigma_d / (f B).
struct DepthErrorBin {
  double z_min_m = 0, z_max_m = 0;
  std::int64_t count = 0;
  double rms_error_m = 0;      ///< empirical RMS of (z - z_true)
  double model_sigma_m = 0;    ///< mean model sigma over the bin's pixels
  double ratio() const { return model_sigma_m > 0 ? rms_error_m / model_sigma_m : 0.0; }
};
/// Bins pixels where both depth and true depth are finite by true depth. Errors beyond
/// `outlier_sigmas` model sigmas are excluded (mismatches, not the noise the model describes)
/// and counted in `outliers`.
std::vector<DepthErrorBin> depthErrorByRange(const cv::Mat& depth_m, const cv::Mat& true_depth_m, const StereoRig& rig,
                                             double disparity_sigma_px, const std::vector<double>& bin_edges_m,
                                             double outlier_sigmas = 5.0, std::int64_t* outliers = nullptr);

}  // namespace footfall::stereo
