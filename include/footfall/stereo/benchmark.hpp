#pragma once
// Synthetic rectified pairs with exact disparity, and the stereo timing benchmark behind
// `footfall bench stereo` and bench/stereo.cpp.

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "footfall/core/json.hpp"
#include "footfall/stereo/config.hpp"

namespace footfall::stereo {

struct SyntheticPair {
  cv::Mat left, right;   ///< CV_8UC1
  cv::Mat disparity;     ///< CV_32FC1 ground truth of the left image
};
/// A textured ground plane seen by a level camera: disparity grows linearly with the image row
/// from 0.15 to 0.8 of `max_disparity_px` (constant along rows, so the right image is an exact
/// horizontal resampling of the left texture).
SyntheticPair makeSyntheticPair(int width, int height, int max_disparity_px, std::uint32_t seed = 1);

struct StereoBenchEntry {
  std::string backend;   ///< "sgbm", "bm", "speckle", "opencv_filter_speckles"
  std::string mode;      ///< SGBM mode, "" otherwise
  int width = 0, height = 0, num_disparities = 0;
  int repeats = 0;
  double ms_p50 = 0, ms_mean = 0, ms_min = 0;
  double bad_2 = 0;      ///< % of GT pixels off by > 2 px or invalid (matchers only)
};
struct StereoBenchOptions {
  int repeats = 5;
  int threads = 2;                ///< OpenCV worker threads (cv::setNumThreads)
  bool include_large = true;      ///< also 1024x1024 / 128
};
/// Times every backend and mode at 512x512/64 (and 1024x1024/128), plus the speckle filter and
/// OpenCV's filterSpeckles as its peer, on synthetic pairs.
std::vector<StereoBenchEntry> runStereoBenchmark(const StereoConfig& config, const StereoBenchOptions& options);
Json toJson(const std::vector<StereoBenchEntry>& entries);

}  // namespace footfall::stereo
