#pragma once
// Disparity -> depth with a per-pixel standard deviation from the first-order stereo error
// model sigma_z = z^2 * sigma_d / (f * B) (paper Sect. III-A; DESIGN.md §1), and the pipeline
// that turns a raw stereo pair into a DepthFrame: rectify, match, speckle filter, depth.

#include <memory>

#include <opencv2/core.hpp>

#include "footfall/core/camera.hpp"
#include "footfall/core/plane.hpp"
#include "footfall/stereo/calibration.hpp"
#include "footfall/stereo/config.hpp"
#include "footfall/stereo/matcher.hpp"
#include "footfall/stereo/rectify.hpp"
#include "footfall/stereo/speckle.hpp"
#include "footfall/stereo/subpixel.hpp"

namespace footfall::stereo {

/// One depth image of the rectified left camera.
struct DepthFrame {
  double timestamp_s = 0.0;
  StereoRig rig;              ///< rectified rig; rig.left is the depth image's camera
  cv::Mat depth_m;            ///< CV_32FC1, depth along the optical axis, NaN = invalid
  cv::Mat sigma_m;            ///< CV_32FC1, depth standard deviation, NaN where depth is
  cv::Mat valid;              ///< CV_8UC1, 255 where depth is valid
  cv::Mat intensity;          ///< CV_8UC1, rectified left image
  double min_depth_m = 0.0;   ///< range limits the frame was cut to
  double max_depth_m = 0.0;

  int width() const { return depth_m.cols; }
  int height() const { return depth_m.rows; }
  std::int64_t validCount() const;
};

/// Builds a DepthFrame from a float disparity (NaN invalid). Pixels with d <= 0 or depth outside
/// [config.min_depth_m, config.max_depth_m] are invalid. Throws Error(Input) if the disparity,
/// intensity and rig sizes differ.
DepthFrame depthFromDisparity(const cv::Mat& disparity, const StereoRig& rig, const StereoConfig& config, const cv::Mat& left_intensity,
                              double timestamp_s);

/// Dominant plane of a depth frame inside `roi` (empty = whole image): total least squares,
/// then repeatedly refit on points within max(min_tol_m, 2.5 RMS) of the plane, so that objects
/// standing on a floor do not bias the floor. Throws Error(Numeric) for < 100 valid points.
struct DepthPlaneFit {
  PlaneFit fit;                ///< on the inliers; plane in the camera frame
  double inlier_fraction = 0;  ///< of the valid pixels in the roi
  std::size_t num_valid = 0;
};
DepthPlaneFit fitDepthPlane(const DepthFrame& frame, cv::Rect roi = cv::Rect(), double min_tol_m = 0.01, int stride_px = 2);

/// Disparity as 16-bit PNG-ready fixed point (value = round(16 * d), 0 = invalid or d <= 0).
cv::Mat disparityToFixed16(const cv::Mat& disparity);
cv::Mat disparityFromFixed16(const cv::Mat& fixed);
/// False-colour BGR rendering (near = warm), black where invalid; max_disparity_px <= 0 uses the
/// image maximum.
cv::Mat colorizeDisparity(const cv::Mat& disparity, double max_disparity_px = 0.0);

/// Options of the sub-pixel stage from the stereo config.
SubpixelOptions subpixelOptions(const StereoConfig& config);

/// Rectify -> match -> speckle filter -> sub-pixel refinement -> depth for one calibrated head.
class StereoPipeline {
 public:
  StereoPipeline(const StereoConfig& config, const StereoCalibration& calib);

  struct Result {
    cv::Mat left_rect, right_rect;
    cv::Mat disparity_raw;   ///< matcher output before the speckle filter
    cv::Mat disparity;       ///< after the speckle filter (if enabled)
    SpeckleStats speckle;
    SubpixelStats subpixel;  ///< zero when stereo.subpixel_refinement is off
    DepthFrame depth;
  };
  Result process(const cv::Mat& left, const cv::Mat& right, double timestamp_s = 0.0);

  const StereoRig& rig() const { return rectifier_.rig(); }
  const Rectifier& rectifier() const { return rectifier_; }
  const StereoConfig& config() const { return config_; }

 private:
  StereoConfig config_;
  Rectifier rectifier_;
  std::unique_ptr<Matcher> matcher_;
};

}  // namespace footfall::stereo
