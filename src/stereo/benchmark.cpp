#include "footfall/stereo/benchmark.hpp"

#include <chrono>
#include <cmath>
#include <random>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "footfall/core/error.hpp"
#include "footfall/core/profiler.hpp"
#include "footfall/stereo/evaluation.hpp"
#include "footfall/stereo/matcher.hpp"
#include "footfall/stereo/speckle.hpp"

namespace footfall::stereo {

SyntheticPair makeSyntheticPair(int width, int height, int max_disparity_px, std::uint32_t seed) {
  if (width < 32 || height < 32 || max_disparity_px < 1 || max_disparity_px >= width)
    fail(ErrorCategory::Input, "synthetic pair: bad size {} x {} / {} disparities", width, height, max_disparity_px);
  // Texture wider than the image by the disparity range so the right view has no border.
  const int tex_w = width + max_disparity_px + 2;
  cv::Mat noise(height, tex_w, CV_32F);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 255.0f);
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < tex_w; ++c) noise.at<float>(r, c) = u(rng);
  cv::Mat texture;
  cv::GaussianBlur(noise, texture, cv::Size(0, 0), 1.2);
  cv::normalize(texture, texture, 10, 245, cv::NORM_MINMAX);

  SyntheticPair p;
  p.disparity.create(height, width, CV_32F);
  cv::Mat map_lx(height, width, CV_32F), map_rx(height, width, CV_32F), map_y(height, width, CV_32F);
  const double d_top = 0.15 * max_disparity_px, d_bottom = 0.8 * max_disparity_px;
  for (int r = 0; r < height; ++r) {
    const float d = static_cast<float>(d_top + (d_bottom - d_top) * r / (height - 1));
    for (int c = 0; c < width; ++c) {
      p.disparity.at<float>(r, c) = d;
      // Left pixel x sees texture column x + max_disp; the right camera sees it at x - d.
      map_lx.at<float>(r, c) = static_cast<float>(c + max_disparity_px);
      map_rx.at<float>(r, c) = static_cast<float>(c + max_disparity_px) + d;
      map_y.at<float>(r, c) = static_cast<float>(r);
    }
  }
  cv::Mat l, rr;
  cv::remap(texture, l, map_lx, map_y, cv::INTER_LINEAR);
  cv::remap(texture, rr, map_rx, map_y, cv::INTER_LINEAR);
  l.convertTo(p.left, CV_8U);
  rr.convertTo(p.right, CV_8U);
  return p;
}

namespace {
template <class F>
std::vector<double> timeIt(int repeats, F&& f) {
  std::vector<double> ms;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  return ms;
}

void fill(StereoBenchEntry& e, const std::vector<double>& ms) {
  const StageStats s = computeStats(ms);
  e.repeats = static_cast<int>(ms.size());
  e.ms_p50 = s.p50_ms;
  e.ms_mean = s.mean_ms;
  e.ms_min = *std::min_element(ms.begin(), ms.end());
}
}  // namespace

std::vector<StereoBenchEntry> runStereoBenchmark(const StereoConfig& config, const StereoBenchOptions& options) {
  if (options.repeats < 1) fail(ErrorCategory::Input, "benchmark repeats must be >= 1");
  if (options.threads < 1) fail(ErrorCategory::Input, "benchmark threads must be >= 1");
  const int old_threads = cv::getNumThreads();
  cv::setNumThreads(options.threads);
  std::vector<StereoBenchEntry> out;
  std::vector<std::pair<int, int>> sizes{{512, 64}};
  if (options.include_large) sizes.emplace_back(1024, 128);
  for (const auto& [size, ndisp] : sizes) {
    const SyntheticPair pair = makeSyntheticPair(size, size, ndisp - 1);
    auto runMatcher = [&](const std::string& backend, const std::string& mode) {
      StereoConfig c = config;
      c.matcher = backend;
      if (!mode.empty()) c.sgbm_mode = mode;
      c.num_disparities_px = ndisp;
      c.min_disparity_px = 0;
      if (backend == "bm" && c.block_size_px < 5) c.block_size_px = 5;
      auto m = makeMatcher(c);
      cv::Mat d = m->compute(pair.left, pair.right);  // warm-up (allocations)
      StereoBenchEntry e{backend, mode, size, size, ndisp};
      fill(e, timeIt(options.repeats, [&] { d = m->compute(pair.left, pair.right); }));
      e.bad_2 = evaluateDisparity(d, pair.disparity).all.total_bad_2;
      out.push_back(e);
      return d;
    };
    cv::Mat disparity;
    for (const char* mode : {"sgbm", "hh", "sgbm_3way", "hh4"}) {
      cv::Mat d = runMatcher("sgbm", mode);
      if (mode == config.sgbm_mode) disparity = d;
    }
    runMatcher("bm", "");
    if (disparity.empty()) disparity = runMatcher("sgbm", config.sgbm_mode);
    const int min_area = config.speckleMinAreaPx(size, size);
    {
      StereoBenchEntry e{"speckle", "", size, size, ndisp};
      fill(e, timeIt(options.repeats, [&] {
             cv::Mat d = disparity.clone();
             removeSpeckles(d, min_area, config.speckle_max_diff_px);
           }));
      out.push_back(e);
    }
    {
      // Peer: OpenCV's filterSpeckles on the fixed-point disparity (same connectivity rule).
      cv::Mat fixed(disparity.size(), CV_16S);
      for (int r = 0; r < fixed.rows; ++r)
        for (int c = 0; c < fixed.cols; ++c) {
          const float d = disparity.at<float>(r, c);
          fixed.at<short>(r, c) = std::isnan(d) ? static_cast<short>(-16) : static_cast<short>(std::lround(16.0f * d));
        }
      StereoBenchEntry e{"opencv_filter_speckles", "", size, size, ndisp};
      fill(e, timeIt(options.repeats, [&] {
             cv::Mat f = fixed.clone();
             cv::filterSpeckles(f, -16, min_area, 16.0 * config.speckle_max_diff_px);
           }));
      out.push_back(e);
    }
  }
  cv::setNumThreads(old_threads);
  return out;
}

Json toJson(const std::vector<StereoBenchEntry>& entries) {
  Json arr = Json::array();
  for (const auto& e : entries)
    arr.push_back(Json{{"backend", e.backend}, {"mode", e.mode},       {"width", e.width},     {"height", e.height},
                       {"num_disparities", e.num_disparities},          {"repeats", e.repeats}, {"ms_p50", e.ms_p50},
                       {"ms_mean", e.ms_mean}, {"ms_min", e.ms_min},   {"bad_2", e.bad_2}});
  return Json{{"benchmark", "stereo"}, {"entries", arr}};
}

}  // namespace footfall::stereo
