#include "footfall/stereo/rectify.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include "footfall/core/error.hpp"

namespace footfall::stereo {

Rectifier::Rectifier(const StereoCalibration& calib, double alpha) : calib_(calib) {
  calib_.validate();
  if (calib_.isRectified()) {
    identity_ = true;
    rig_ = calib_.rectifiedRig();
    return;
  }
  cv::Mat K1, K2, R, T;
  cv::eigen2cv(calib_.left.K, K1);
  cv::eigen2cv(calib_.right.K, K2);
  Eigen::Matrix3d Rm = calib_.T_right_left.linear();
  Eigen::Vector3d Tm = calib_.T_right_left.translation();
  cv::eigen2cv(Rm, R);
  cv::eigen2cv(Tm, T);
  const cv::Mat D1 = cv::Mat(calib_.left.distortion, true).reshape(1, 1);
  const cv::Mat D2 = cv::Mat(calib_.right.distortion, true).reshape(1, 1);
  const cv::Size size(calib_.left.width, calib_.left.height);
  cv::Mat Q;
  cv::stereoRectify(K1, D1, K2, D2, size, R, T, R1_, R2_, P1_, P2_, Q, cv::CALIB_ZERO_DISPARITY, alpha);
  // Horizontal rig only: the rectified right camera must sit on the -x side in its P (Tx < 0).
  const double fx = P2_.at<double>(0, 0), tx = P2_.at<double>(0, 3);
  if (std::abs(P2_.at<double>(1, 3)) > 1e-6 * std::abs(tx) || !(tx < 0))
    fail(ErrorCategory::Input, "calibration is not a left/right horizontal stereo pair (rectified right camera offset {}, {})", tx,
         P2_.at<double>(1, 3));
  cv::initUndistortRectifyMap(K1, D1, R1_, P1_, size, CV_32FC1, map_left_x_, map_left_y_);
  cv::initUndistortRectifyMap(K2, D2, R2_, P2_, size, CV_32FC1, map_right_x_, map_right_y_);
  Eigen::Matrix3d Kr;
  cv::cv2eigen(P1_(cv::Rect(0, 0, 3, 3)), Kr);
  cv::cv2eigen(R1_, R_rect_left_);
  rig_.left = PinholeCamera::fromK(Kr, size.width, size.height);
  rig_.baseline_m = -tx / fx;
  rig_.validate();
}

void Rectifier::apply(const cv::Mat& left, const cv::Mat& right, cv::Mat& left_rect, cv::Mat& right_rect) const {
  if (left.empty() || right.empty()) fail(ErrorCategory::Input, "empty stereo image");
  if (left.size() != right.size())
    fail(ErrorCategory::Input, "left image is {} x {} but right image is {} x {}", left.cols, left.rows, right.cols, right.rows);
  if (left.cols != calib_.left.width || left.rows != calib_.left.height)
    fail(ErrorCategory::Input, "images are {} x {} but the calibration is for {} x {}", left.cols, left.rows, calib_.left.width,
         calib_.left.height);
  if (identity_) {
    left_rect = left;
    right_rect = right;
    return;
  }
  cv::remap(left, left_rect, map_left_x_, map_left_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  cv::remap(right, right_rect, map_right_x_, map_right_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
}

namespace {
Eigen::Vector2d rectifyPixel(const Eigen::Vector2d& uv, const CameraCalibration& cam, const cv::Mat& R, const cv::Mat& P) {
  cv::Mat K;
  cv::eigen2cv(cam.K, K);
  std::vector<cv::Point2d> in{{uv.x(), uv.y()}}, out;
  cv::undistortPoints(in, out, K, cv::Mat(cam.distortion, true).reshape(1, 1), R, P);
  return {out[0].x, out[0].y};
}
}  // namespace

Eigen::Vector2d Rectifier::rectifyLeftPixel(const Eigen::Vector2d& uv) const {
  return identity_ ? uv : rectifyPixel(uv, calib_.left, R1_, P1_);
}
Eigen::Vector2d Rectifier::rectifyRightPixel(const Eigen::Vector2d& uv) const {
  return identity_ ? uv : rectifyPixel(uv, calib_.right, R2_, P2_);
}

VerticalOffsetStats measureVerticalOffset(const cv::Mat& left_rect, const cv::Mat& right_rect, int max_disparity_px, int search_rows_px,
                                          int max_features) {
  if (left_rect.size() != right_rect.size() || left_rect.empty()) fail(ErrorCategory::Input, "measureVerticalOffset: pair sizes differ");
  cv::Mat l, r;
  if (left_rect.channels() == 3) cv::cvtColor(left_rect, l, cv::COLOR_BGR2GRAY); else l = left_rect;
  if (right_rect.channels() == 3) cv::cvtColor(right_rect, r, cv::COLOR_BGR2GRAY); else r = right_rect;
  constexpr int kHalf = 7;  // 15x15 template
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(l, corners, max_features, 0.01, 10, cv::noArray(), 5);
  std::vector<double> offsets;
  for (const auto& c : corners) {
    const int x = static_cast<int>(std::lround(c.x)), y = static_cast<int>(std::lround(c.y));
    const int x0 = x - max_disparity_px - kHalf, y0 = y - search_rows_px - kHalf;
    if (x - kHalf < 0 || x + kHalf >= l.cols || y0 < 0 || y + search_rows_px + kHalf >= l.rows || x0 < 0) continue;
    const cv::Mat tmpl = l(cv::Rect(x - kHalf, y - kHalf, 2 * kHalf + 1, 2 * kHalf + 1));
    const cv::Mat area = r(cv::Rect(x0, y0, max_disparity_px + 2 * kHalf + 1, 2 * search_rows_px + 2 * kHalf + 1));
    cv::Mat score;
    cv::matchTemplate(area, tmpl, score, cv::TM_CCOEFF_NORMED);
    double best = 0, second = -1;
    cv::Point at;
    cv::minMaxLoc(score, nullptr, &best, nullptr, &at);
    // Reject ambiguous or weak matches: the second-best peak outside the best's neighbourhood.
    cv::Mat masked = score.clone();
    cv::rectangle(masked, cv::Rect(at.x - 3, at.y - 3, 7, 7), cv::Scalar(-1), cv::FILLED);
    cv::minMaxLoc(masked, nullptr, &second);
    if (best < 0.9 || second > best - 0.05) continue;
    if (at.y <= 0 || at.y >= score.rows - 1) continue;
    // Parabola through the three scores around the peak gives the sub-pixel row.
    const float sm = score.at<float>(at.y - 1, at.x), s0 = score.at<float>(at.y, at.x), sp = score.at<float>(at.y + 1, at.x);
    const double denom = sm - 2.0 * s0 + sp;
    const double dy = std::abs(denom) > 1e-9 ? 0.5 * (sm - sp) / denom : 0.0;
    const double y_right = y0 + kHalf + at.y + dy;
    offsets.push_back(y - y_right);
  }
  VerticalOffsetStats s;
  s.num_matches = static_cast<int>(offsets.size());
  if (offsets.empty()) return s;
  std::vector<double> abs_off;
  for (const double o : offsets) {
    s.mean_px += o;
    s.mean_abs_px += std::abs(o);
    abs_off.push_back(std::abs(o));
  }
  s.mean_px /= static_cast<double>(offsets.size());
  s.mean_abs_px /= static_cast<double>(offsets.size());
  std::sort(abs_off.begin(), abs_off.end());
  s.p95_abs_px = abs_off[static_cast<std::size_t>(0.95 * static_cast<double>(abs_off.size() - 1))];
  return s;
}

}  // namespace footfall::stereo
