#pragma once
// Dense disparity on a rectified pair. Backends: OpenCV StereoSGBM (modes sgbm, hh, sgbm_3way,
// hh4; Hirschmueller's Semi-Global Matching as the Multisense SL ran on board, paper Sect.
// III-A) and StereoBM (block matching, for comparison). OpenCV's own speckle filter is off: the
// paper's pre-filter is speckle.hpp, applied by the pipeline.

#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "footfall/stereo/config.hpp"

namespace footfall::stereo {

class Matcher {
 public:
  virtual ~Matcher() = default;
  /// Disparity of the left image in pixels (CV_32FC1, 1/16 px resolution), NaN where no match
  /// survived. Inputs: 8-bit grey or BGR, same size (converted to grey). Throws Error(Input)
  /// for a size mismatch, an unsupported pixel type or a disparity range wider than the image.
  virtual cv::Mat compute(const cv::Mat& left, const cv::Mat& right) = 0;
  virtual std::string name() const = 0;
};

/// The backend `config.matcher` names, with every parameter from the config.
std::unique_ptr<Matcher> makeMatcher(const StereoConfig& config);
/// OpenCV's StereoSGBM with its own defaults (create(0, num_disparities, 3), everything else
/// untouched): the reference the tuned matcher is compared with.
std::unique_ptr<Matcher> makeOpenCvDefaultSgbm(int num_disparities_px);

/// 8-bit grey copy of an 8-bit grey/BGR/BGRA image; Error(Input) naming `what` otherwise.
cv::Mat toGray8(const cv::Mat& image, const char* what);
/// Throws Error(Input) if the pair cannot be matched with this disparity range.
void checkStereoPair(const cv::Mat& left, const cv::Mat& right, int min_disparity_px, int num_disparities_px);

}  // namespace footfall::stereo
