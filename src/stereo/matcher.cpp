#include "footfall/stereo/matcher.hpp"

#include <cmath>
#include <limits>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "footfall/core/error.hpp"

namespace footfall::stereo {

cv::Mat toGray8(const cv::Mat& image, const char* what) {
  if (image.empty()) fail(ErrorCategory::Input, "{} image is empty", what);
  if (image.depth() != CV_8U) fail(ErrorCategory::Input, "{} image must have 8-bit pixels (OpenCV depth {})", what, image.depth());
  cv::Mat gray;
  switch (image.channels()) {
    case 1: gray = image; break;
    case 3: cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY); break;
    case 4: cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY); break;
    default: fail(ErrorCategory::Input, "{} image has {} channels; 1, 3 or 4 expected", what, image.channels());
  }
  return gray;
}

void checkStereoPair(const cv::Mat& left, const cv::Mat& right, int min_disparity_px, int num_disparities_px) {
  if (left.empty() || right.empty()) fail(ErrorCategory::Input, "empty stereo image");
  if (left.size() != right.size())
    fail(ErrorCategory::Input, "left image is {} x {} but right image is {} x {}", left.cols, left.rows, right.cols, right.rows);
  if (num_disparities_px <= 0 || num_disparities_px % 16 != 0)
    fail(ErrorCategory::Input, "disparity range must be a positive multiple of 16, got {}", num_disparities_px);
  if (min_disparity_px < 0 || min_disparity_px + num_disparities_px >= left.cols)
    fail(ErrorCategory::Input, "disparity range [{}, {}) is impossible for an image {} px wide", min_disparity_px,
         min_disparity_px + num_disparities_px, left.cols);
}

namespace {

/// OpenCV's fixed-point CV_16S output (16 * d, invalid = (min_disp - 1) * 16) to float px, NaN invalid.
cv::Mat fixedToFloat(const cv::Mat& fixed, int min_disparity_px) {
  cv::Mat out(fixed.size(), CV_32F);
  const int invalid_below = min_disparity_px * 16;
  for (int r = 0; r < fixed.rows; ++r) {
    const short* src = fixed.ptr<short>(r);
    float* dst = out.ptr<float>(r);
    for (int c = 0; c < fixed.cols; ++c)
      dst[c] = src[c] < invalid_below ? std::numeric_limits<float>::quiet_NaN() : static_cast<float>(src[c]) / 16.0f;
  }
  return out;
}

class OpenCvMatcher final : public Matcher {
 public:
  OpenCvMatcher(cv::Ptr<cv::StereoMatcher> m, std::string name) : matcher_(std::move(m)), name_(std::move(name)) {}
  cv::Mat compute(const cv::Mat& left, const cv::Mat& right) override {
    checkStereoPair(left, right, matcher_->getMinDisparity(), matcher_->getNumDisparities());
    const cv::Mat l = toGray8(left, "left"), r = toGray8(right, "right");
    cv::Mat fixed;
    try {
      matcher_->compute(l, r, fixed);
    } catch (const cv::Exception& e) {
      fail(ErrorCategory::Input, "{} failed on a {} x {} pair: {}", name_, l.cols, l.rows, e.what());
    }
    return fixedToFloat(fixed, matcher_->getMinDisparity());
  }
  std::string name() const override { return name_; }

 private:
  cv::Ptr<cv::StereoMatcher> matcher_;
  std::string name_;
};

int sgbmMode(const std::string& mode) {
  if (mode == "sgbm") return cv::StereoSGBM::MODE_SGBM;
  if (mode == "hh") return cv::StereoSGBM::MODE_HH;
  if (mode == "sgbm_3way") return cv::StereoSGBM::MODE_SGBM_3WAY;
  if (mode == "hh4") return cv::StereoSGBM::MODE_HH4;
  fail(ErrorCategory::Config, "stereo.sgbm_mode '{}' is not one of sgbm, hh, sgbm_3way, hh4", mode);
}

}  // namespace

std::unique_ptr<Matcher> makeMatcher(const StereoConfig& config) {
  config.validate();
  const int b = config.block_size_px;
  if (config.matcher == "bm") {
    auto bm = cv::StereoBM::create(config.num_disparities_px, b);
    bm->setMinDisparity(config.min_disparity_px);
    bm->setUniquenessRatio(config.uniqueness_ratio_pct);
    bm->setDisp12MaxDiff(config.disp12_max_diff_px);
    bm->setPreFilterCap(config.pre_filter_cap);
    bm->setTextureThreshold(config.bm_texture_threshold);
    bm->setSpeckleWindowSize(0);
    return std::make_unique<OpenCvMatcher>(bm, "bm");
  }
  // P1/P2 defaults follow OpenCV's recommendation for single-channel input.
  const int p1 = config.p1 > 0 ? config.p1 : 8 * b * b;
  const int p2 = config.p2 > 0 ? config.p2 : std::max(32 * b * b, p1 + 1);
  auto sgbm = cv::StereoSGBM::create(config.min_disparity_px, config.num_disparities_px, b, p1, p2, config.disp12_max_diff_px,
                                     config.pre_filter_cap, config.uniqueness_ratio_pct, 0, 0, sgbmMode(config.sgbm_mode));
  return std::make_unique<OpenCvMatcher>(sgbm, "sgbm/" + config.sgbm_mode);
}

std::unique_ptr<Matcher> makeOpenCvDefaultSgbm(int num_disparities_px) {
  if (num_disparities_px <= 0 || num_disparities_px % 16 != 0)
    fail(ErrorCategory::Input, "disparity range must be a positive multiple of 16, got {}", num_disparities_px);
  return std::make_unique<OpenCvMatcher>(cv::StereoSGBM::create(0, num_disparities_px, 3), "opencv-default-sgbm");
}

}  // namespace footfall::stereo
