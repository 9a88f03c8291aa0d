#pragma once
// Rectification of an unrectified (distorted, converged) stereo pair with OpenCV's
// stereoRectify + initUndistortRectifyMap + remap. Later stages only see the rectified rig.

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "footfall/core/camera.hpp"
#include "footfall/stereo/calibration.hpp"

namespace footfall::stereo {

class Rectifier {
 public:
  /// `alpha` as in cv::stereoRectify: 0 keeps only valid pixels, 1 keeps every source pixel.
  /// An already-rectified calibration gives an identity rectifier (images pass through).
  explicit Rectifier(const StereoCalibration& calib, double alpha = 0.0);

  const StereoRig& rig() const { return rig_; }
  bool isIdentity() const { return identity_; }
  const StereoCalibration& calibration() const { return calib_; }

  /// Rectifies one pair. Throws Error(Input) if the images do not have the calibrated size or
  /// differ from each other.
  void apply(const cv::Mat& left, const cv::Mat& right, cv::Mat& left_rect, cv::Mat& right_rect) const;

  /// Raw left/right pixel -> rectified pixel (undistort + rectifying rotation + new K).
  Eigen::Vector2d rectifyLeftPixel(const Eigen::Vector2d& uv) const;
  Eigen::Vector2d rectifyRightPixel(const Eigen::Vector2d& uv) const;
  /// Left-camera rotation into the rectified frame (x_rect = R_rect_left * x_left).
  const Eigen::Matrix3d& R_rect_left() const { return R_rect_left_; }

 private:
  StereoCalibration calib_;
  StereoRig rig_;
  bool identity_ = false;
  Eigen::Matrix3d R_rect_left_ = Eigen::Matrix3d::Identity();
  cv::Mat R1_, R2_, P1_, P2_;
  cv::Mat map_left_x_, map_left_y_, map_right_x_, map_right_y_;
};

/// Vertical misalignment of a rectified pair measured on matched features: corners in the left
/// image (Shi-Tomasi) are matched into the right image by normalised cross-correlation over a
/// window of +-`search_rows_px` rows and [0, max_disparity_px] columns, refined to sub-pixel.
struct VerticalOffsetStats {
  int num_matches = 0;
  double mean_abs_px = 0.0;   ///< mean |y_left - y_right|
  double mean_px = 0.0;       ///< signed mean (a systematic shift)
  double p95_abs_px = 0.0;
};
VerticalOffsetStats measureVerticalOffset(const cv::Mat& left_rect, const cv::Mat& right_rect, int max_disparity_px = 96,
                                          int search_rows_px = 8, int max_features = 400);

}  // namespace footfall::stereo
