#include "footfall/stereo/evaluation.hpp"

#include <cmath>

#include "footfall/core/error.hpp"

namespace footfall::stereo {
namespace {

struct Accumulator {
  std::int64_t n = 0, invalid = 0, valid = 0;
  std::int64_t bad[4] = {0, 0, 0, 0};
  double sum_abs = 0, sum_sq = 0;
  void add(float estimate, float truth) {
    ++n;
    if (!(std::isfinite(estimate) && estimate > 0.0f)) {
      ++invalid;
      return;
    }
    ++valid;
    const double e = std::abs(static_cast<double>(estimate) - static_cast<double>(truth));
    constexpr double kThresholds[4] = {0.5, 1.0, 2.0, 4.0};
    for (int i = 0; i < 4; ++i) bad[i] += e > kThresholds[i];
    sum_abs += e;
    sum_sq += e * e;
  }
  DisparityErrorStats stats() const {
    DisparityErrorStats s;
    s.num_pixels = n;
    if (n == 0) return s;
    const double pct = 100.0 / static_cast<double>(n);
    s.bad_0_5 = pct * static_cast<double>(bad[0]);
    s.bad_1 = pct * static_cast<double>(bad[1]);
    s.bad_2 = pct * static_cast<double>(bad[2]);
    s.bad_4 = pct * static_cast<double>(bad[3]);
    s.invalid = pct * static_cast<double>(invalid);
    s.total_bad_2 = s.bad_2 + s.invalid;
    if (valid > 0) {
      s.avg_err = sum_abs / static_cast<double>(valid);
      s.rms_err = std::sqrt(sum_sq / static_cast<double>(valid));
    }
    return s;
  }
};

}  // namespace

DisparityEvaluation evaluateDisparity(const cv::Mat& disparity, const cv::Mat& gt, const cv::Mat& mask) {
  if (disparity.type() != CV_32FC1 || gt.type() != CV_32FC1) fail(ErrorCategory::Input, "evaluateDisparity needs CV_32FC1 images");
  if (disparity.size() != gt.size())
    fail(ErrorCategory::Input, "disparity is {} x {} but the ground truth is {} x {}", disparity.cols, disparity.rows, gt.cols, gt.rows);
  if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != gt.size()))
    fail(ErrorCategory::Input, "the mask must be an 8-bit single-channel image of the ground truth's size ({} x {})", gt.cols, gt.rows);
  Accumulator all, nonocc;
  for (int r = 0; r < gt.rows; ++r) {
    const float* g = gt.ptr<float>(r);
    const float* d = disparity.ptr<float>(r);
    const std::uint8_t* m = mask.empty() ? nullptr : mask.ptr<std::uint8_t>(r);
    for (int c = 0; c < gt.cols; ++c) {
      if (!(std::isfinite(g[c]) && g[c] > 0.0f)) continue;
      if (m && m[c] == 0) continue;
      all.add(d[c], g[c]);
      if (!m || m[c] == 255) nonocc.add(d[c], g[c]);
    }
  }
  if (all.n == 0) fail(ErrorCategory::Input, "the ground truth has no known pixel");
  return {all.stats(), nonocc.stats()};
}

Json toJson(const DisparityErrorStats& s) {
  return Json{{"num_pixels", s.num_pixels}, {"bad_0_5", s.bad_0_5}, {"bad_1", s.bad_1},     {"bad_2", s.bad_2},
              {"bad_4", s.bad_4},           {"invalid", s.invalid}, {"total_bad_2", s.total_bad_2},
              {"avg_err", s.avg_err},       {"rms_err", s.rms_err}};
}

Json toJson(const DisparityEvaluation& e) { return Json{{"all", toJson(e.all)}, {"nonocc", toJson(e.nonocc)}}; }

std::vector<DepthErrorBin> depthErrorByRange(const cv::Mat& depth_m, const cv::Mat& true_depth_m, const StereoRig& rig,
                                             double disparity_sigma_px, const std::vector<double>& bin_edges_m, double outlier_sigmas,
                                             std::int64_t* outliers) {
  if (depth_m.type() != CV_32FC1 || true_depth_m.type() != CV_32FC1 || depth_m.size() != true_depth_m.size())
    fail(ErrorCategory::Input, "depthErrorByRange needs two CV_32FC1 images of one size");
  if (bin_edges_m.size() < 2) fail(ErrorCategory::Input, "depthErrorByRange needs at least two bin edges");
  for (std::size_t i = 1; i < bin_edges_m.size(); ++i)
    if (!(bin_edges_m[i] > bin_edges_m[i - 1])) fail(ErrorCategory::Input, "depth bin edges must increase");
  rig.validate();
  std::vector<DepthErrorBin> bins(bin_edges_m.size() - 1);
  std::vector<double> sum_sq(bins.size(), 0.0), sum_sigma(bins.size(), 0.0);
  for (std::size_t i = 0; i < bins.size(); ++i) {
    bins[i].z_min_m = bin_edges_m[i];
    bins[i].z_max_m = bin_edges_m[i + 1];
  }
  std::int64_t n_out = 0;
  for (int r = 0; r < depth_m.rows; ++r)
    for (int c = 0; c < depth_m.cols; ++c) {
      const float z = depth_m.at<float>(r, c), zt = true_depth_m.at<float>(r, c);
      if (!std::isfinite(z) || !std::isfinite(zt) || zt < bin_edges_m.front() || zt >= bin_edges_m.back()) continue;
      std::size_t b = 0;
      while (zt >= bin_edges_m[b + 1]) ++b;
      const double sigma = rig.depthSigma(zt, disparity_sigma_px);
      const double e = static_cast<double>(z) - static_cast<double>(zt);
      if (std::abs(e) > outlier_sigmas * sigma) {
        ++n_out;
        continue;
      }
      ++bins[b].count;
      sum_sq[b] += e * e;
      sum_sigma[b] += sigma;
    }
  for (std::size_t i = 0; i < bins.size(); ++i)
    if (bins[i].count > 0) {
      bins[i].rms_error_m = std::sqrt(sum_sq[i] / static_cast<double>(bins[i].count));
      bins[i].model_sigma_m = sum_sigma[i] / static_cast<double>(bins[i].count);
    }
  if (outliers) *outliers = n_out;
  return bins;
}

}  // namespace footfall::stereo
