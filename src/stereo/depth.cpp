#include "footfall/stereo/depth.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "footfall/core/error.hpp"

namespace footfall::stereo {

std::int64_t DepthFrame::validCount() const { return valid.empty() ? 0 : cv::countNonZero(valid); }

DepthFrame depthFromDisparity(const cv::Mat& disparity, const StereoRig& rig, const StereoConfig& config, const cv::Mat& left_intensity,
                              double timestamp_s) {
  rig.validate();
  config.validate();
  if (disparity.type() != CV_32FC1) fail(ErrorCategory::Input, "depthFromDisparity needs a CV_32FC1 disparity");
  if (disparity.cols != rig.left.width || disparity.rows != rig.left.height)
    fail(ErrorCategory::Input, "disparity is {} x {} but the rig camera is {} x {}", disparity.cols, disparity.rows, rig.left.width,
         rig.left.height);
  DepthFrame f;
  f.timestamp_s = timestamp_s;
  f.rig = rig;
  f.min_depth_m = config.min_depth_m;
  f.max_depth_m = config.max_depth_m;
  if (!left_intensity.empty()) {
    if (left_intensity.size() != disparity.size())
      fail(ErrorCategory::Input, "left intensity is {} x {} but the disparity is {} x {}", left_intensity.cols, left_intensity.rows,
           disparity.cols, disparity.rows);
    f.intensity = toGray8(left_intensity, "left").clone();
  }
  f.depth_m.create(disparity.size(), CV_32F);
  f.sigma_m.create(disparity.size(), CV_32F);
  f.valid = cv::Mat::zeros(disparity.size(), CV_8U);
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  const double fB = rig.left.fx * rig.baseline_m;
  const double sigma_d = config.disparity_sigma_px;
  for (int r = 0; r < disparity.rows; ++r) {
    const float* d = disparity.ptr<float>(r);
    float* z = f.depth_m.ptr<float>(r);
    float* s = f.sigma_m.ptr<float>(r);
    std::uint8_t* v = f.valid.ptr<std::uint8_t>(r);
    for (int c = 0; c < disparity.cols; ++c) {
      z[c] = s[c] = kNaN;
      if (!(d[c] > 0.0f)) continue;  // NaN or non-positive
      const double depth = fB / d[c];
      if (depth < config.min_depth_m || depth > config.max_depth_m) continue;
      z[c] = static_cast<float>(depth);
      // sigma_z = |dz/dd| sigma_d = (f B / d^2) sigma_d = z^2 sigma_d / (f B).
      s[c] = static_cast<float>(depth * depth * sigma_d / fB);
      v[c] = 255;
    }
  }
  return f;
}

DepthPlaneFit fitDepthPlane(const DepthFrame& frame, cv::Rect roi, double min_tol_m, int stride_px) {
  if (roi.empty()) roi = cv::Rect(0, 0, frame.width(), frame.height());
  roi &= cv::Rect(0, 0, frame.width(), frame.height());
  if (stride_px < 1) fail(ErrorCategory::Input, "fitDepthPlane: stride must be >= 1");
  std::vector<Eigen::Vector3d> pts;
  for (int r = roi.y; r < roi.y + roi.height; r += stride_px)
    for (int c = roi.x; c < roi.x + roi.width; c += stride_px)
      if (frame.valid.at<std::uint8_t>(r, c)) pts.push_back(frame.rig.left.unproject(c, r, frame.depth_m.at<float>(r, c)));
  if (pts.size() < 100) fail(ErrorCategory::Numeric, "too few valid depth pixels ({}) to fit a plane", pts.size());
  DepthPlaneFit out;
  out.num_valid = pts.size();
  PlaneFit fit = fitPlane(pts);
  std::vector<Eigen::Vector3d> inliers = pts;
  for (int it = 0; it < 20; ++it) {
    const double tol = std::max(min_tol_m, 2.5 * fit.rms_residual_m);
    std::vector<Eigen::Vector3d> keep;
    for (const auto& p : pts)
      if (std::abs(fit.plane.signedDistance(p)) <= tol) keep.push_back(p);
    if (keep.size() < 100) break;
    const bool same = keep.size() == inliers.size();
    inliers = std::move(keep);
    fit = fitPlane(inliers);
    if (same) break;
  }
  out.fit = fit;
  out.inlier_fraction = static_cast<double>(inliers.size()) / static_cast<double>(pts.size());
  return out;
}

cv::Mat disparityToFixed16(const cv::Mat& disparity) {
  if (disparity.type() != CV_32FC1) fail(ErrorCategory::Input, "disparityToFixed16 needs CV_32FC1");
  cv::Mat out(disparity.size(), CV_16U);
  for (int r = 0; r < disparity.rows; ++r) {
    const float* d = disparity.ptr<float>(r);
    std::uint16_t* o = out.ptr<std::uint16_t>(r);
    for (int c = 0; c < disparity.cols; ++c)
      o[c] = d[c] > 0.0f ? static_cast<std::uint16_t>(std::min(65535.0f, std::round(16.0f * d[c]))) : 0;
  }
  return out;
}

cv::Mat disparityFromFixed16(const cv::Mat& fixed) {
  if (fixed.type() != CV_16UC1) fail(ErrorCategory::Input, "a 16-bit single-channel disparity image is expected");
  cv::Mat out(fixed.size(), CV_32F);
  for (int r = 0; r < fixed.rows; ++r) {
    const std::uint16_t* i = fixed.ptr<std::uint16_t>(r);
    float* o = out.ptr<float>(r);
    for (int c = 0; c < fixed.cols; ++c) o[c] = i[c] ? static_cast<float>(i[c]) / 16.0f : std::numeric_limits<float>::quiet_NaN();
  }
  return out;
}

cv::Mat colorizeDisparity(const cv::Mat& disparity, double max_disparity_px) {
  if (disparity.type() != CV_32FC1) fail(ErrorCategory::Input, "colorizeDisparity needs CV_32FC1");
  double max_d = max_disparity_px;
  if (!(max_d > 0)) {
    max_d = 1.0;
    for (int r = 0; r < disparity.rows; ++r)
      for (int c = 0; c < disparity.cols; ++c)
        if (const float d = disparity.at<float>(r, c); d > max_d) max_d = d;
  }
  cv::Mat scaled(disparity.size(), CV_8U), invalid(disparity.size(), CV_8U);
  for (int r = 0; r < disparity.rows; ++r)
    for (int c = 0; c < disparity.cols; ++c) {
      const float d = disparity.at<float>(r, c);
      const bool ok = d > 0.0f;
      invalid.at<std::uint8_t>(r, c) = ok ? 0 : 255;
      scaled.at<std::uint8_t>(r, c) = ok ? cv::saturate_cast<std::uint8_t>(255.0 * d / max_d) : 0;
    }
  cv::Mat color;
  cv::applyColorMap(scaled, color, cv::COLORMAP_TURBO);
  color.setTo(cv::Scalar(0, 0, 0), invalid);
  return color;
}

StereoPipeline::StereoPipeline(const StereoConfig& config, const StereoCalibration& calib)
    : config_(config), rectifier_(calib), matcher_(makeMatcher(config)) {
  config_.validate();
  const int w = rectifier_.rig().left.width;
  if (config_.min_disparity_px + config_.num_disparities_px >= w)
    fail(ErrorCategory::Input, "disparity range [{}, {}) is impossible for an image {} px wide", config_.min_disparity_px,
         config_.min_disparity_px + config_.num_disparities_px, w);
}

StereoPipeline::Result StereoPipeline::process(const cv::Mat& left, const cv::Mat& right, double timestamp_s) {
  Result r;
  rectifier_.apply(left, right, r.left_rect, r.right_rect);
  r.disparity_raw = matcher_->compute(r.left_rect, r.right_rect);
  r.disparity = r.disparity_raw.clone();
  if (config_.speckle_filter)
    r.speckle = removeSpeckles(r.disparity, config_.speckleMinAreaPx(r.disparity.cols, r.disparity.rows), config_.speckle_max_diff_px);
  if (config_.subpixel_refinement)
    r.subpixel = refineDisparity(toGray8(r.left_rect, "left image"), toGray8(r.right_rect, "right image"), r.disparity,
                                 subpixelOptions(config_));
  r.depth = depthFromDisparity(r.disparity, rectifier_.rig(), config_, r.left_rect, timestamp_s);
  return r;
}

SubpixelOptions subpixelOptions(const StereoConfig& config) {
  SubpixelOptions o;
  o.window_px = config.subpixel_window_px;
  o.iterations = config.subpixel_iterations;
  o.edge_jump_px = config.subpixel_edge_jump_px;
  return o;
}

}  // namespace footfall::stereo
