#include "footfall/stereo/subpixel.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <opencv2/imgproc.hpp>

#include "footfall/core/error.hpp"

namespace footfall::stereo {

SubpixelStats refineDisparity(const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity, const SubpixelOptions& options) {
  if (options.window_px < 3 || options.window_px % 2 == 0)
    fail(ErrorCategory::Config, "sub-pixel window must be odd and >= 3, got {}", options.window_px);
  if (options.iterations < 1 || options.iterations > 20)
    fail(ErrorCategory::Config, "sub-pixel iterations must be in [1, 20], got {}", options.iterations);
  if (!(options.max_shift_px > 0)) fail(ErrorCategory::Config, "sub-pixel max_shift_px must be positive");
  if (!(options.min_gradient >= 0)) fail(ErrorCategory::Config, "sub-pixel min_gradient must be >= 0");
  if (!(options.edge_jump_px >= 0)) fail(ErrorCategory::Config, "sub-pixel edge_jump_px must be >= 0");
  if (left.type() != CV_8UC1 || right.type() != CV_8UC1 || disparity.type() != CV_32FC1)
    fail(ErrorCategory::Input, "sub-pixel refinement needs 8-bit grey images and a float disparity");
  if (left.size() != right.size() || left.size() != disparity.size())
    fail(ErrorCategory::Input, "sub-pixel refinement: image sizes differ ({}x{}, {}x{}, disparity {}x{})", left.cols, left.rows,
         right.cols, right.rows, disparity.cols, disparity.rows);

  const int rows = left.rows, cols = left.cols;
  cv::Mat L, R, gx;
  left.convertTo(L, CV_32F);
  right.convertTo(R, CV_32F);
  // Central difference: the derivative of the bilinear interpolant the warp samples.
  cv::Sobel(R, gx, CV_32F, 1, 0, 1, 0.5);

  const cv::Size window(options.window_px, options.window_px);
  const double sigma = options.window_px / 4.0;
  cv::Mat L_mean;
  cv::boxFilter(L, L_mean, CV_32F, window);
  const cv::Mat L0 = L - L_mean;

  const cv::Mat original = disparity.clone();
  cv::Mat valid(rows, cols, CV_8UC1);
  for (int y = 0; y < rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    auto* v = valid.ptr<std::uint8_t>(y);
    for (int x = 0; x < cols; ++x) v[x] = std::isfinite(d[x]) && x - d[x] >= 1.0f && x - d[x] <= cols - 2.0f ? 255 : 0;
  }
  // Depth edges of the matcher's disparity: every pixel whose window (half = window_px / 2) reaches
  // one keeps the matcher's value. The updates below are window sums of the neighbours'
  // residuals, so across an edge the foreground's residuals would drag the background's
  // disparities towards it over half a window, a ramp where the step was.
  cv::Mat frozen(rows, cols, CV_8UC1, cv::Scalar(0));
  if (options.edge_jump_px > 0) {
    const float jump = static_cast<float>(options.edge_jump_px);
    cv::Mat edge(rows, cols, CV_8UC1, cv::Scalar(0));
    for (int y = 0; y < rows; ++y) {
      const float* d = original.ptr<float>(y);
      const float* up = y > 0 ? original.ptr<float>(y - 1) : nullptr;
      const float* down = y + 1 < rows ? original.ptr<float>(y + 1) : nullptr;
      auto* ed = edge.ptr<std::uint8_t>(y);
      for (int x = 0; x < cols; ++x) {
        if (!std::isfinite(d[x])) continue;
        auto differs = [&](float n) { return !std::isfinite(n) || std::abs(n - d[x]) > jump; };
        ed[x] = (x > 0 && differs(d[x - 1])) || (x + 1 < cols && differs(d[x + 1])) || (up && differs(up[x])) ||
                        (down && differs(down[x]))
                    ? 255
                    : 0;
      }
    }
    cv::dilate(edge, frozen, cv::Mat::ones(options.window_px, options.window_px, CV_8UC1));
  }
  cv::Mat map_x(rows, cols, CV_32F), map_y(rows, cols, CV_32F);
  for (int y = 0; y < rows; ++y) map_y.row(y).setTo(static_cast<float>(y));

  cv::Mat Rw, Gw, Rw_mean, e, ge, gg, refined(rows, cols, CV_8UC1, cv::Scalar(0));
  const float min_gg = static_cast<float>(options.min_gradient * options.min_gradient);  // the Gaussian sums are means
  const float max_shift = static_cast<float>(options.max_shift_px);
  // Zero-mean photometric residual of every pixel's window at the current disparities.
  auto residual = [&](bool with_gradient) {
    for (int y = 0; y < rows; ++y) {
      const float* d = disparity.ptr<float>(y);
      const auto* v = valid.ptr<std::uint8_t>(y);
      float* mx = map_x.ptr<float>(y);
      for (int x = 0; x < cols; ++x) mx[x] = v[x] ? static_cast<float>(x) - d[x] : static_cast<float>(x);
    }
    cv::remap(R, Rw, map_x, map_y, cv::INTER_CUBIC, cv::BORDER_REPLICATE);
    if (with_gradient) cv::remap(gx, Gw, map_x, map_y, cv::INTER_CUBIC, cv::BORDER_REPLICATE);
    cv::boxFilter(Rw, Rw_mean, CV_32F, window);
    e = L0 - (Rw - Rw_mean);
  };
  cv::Mat ssd_start, ssd_end;
  for (int it = 0; it < options.iterations; ++it) {
    residual(true);
    if (it == 0) cv::GaussianBlur(e.mul(e), ssd_start, window, sigma);
    // Gaussian window weights: their spectrum is positive, so the simultaneous per-pixel updates
    // damp every spatial frequency of the disparity error (a box window's negative side lobes
    // amplify some and make the iteration diverge).
    cv::GaussianBlur(Gw.mul(e), ge, window, sigma);
    cv::GaussianBlur(Gw.mul(Gw), gg, window, sigma);
    // Residual r(delta) = L0 - Rw0(x - d - delta) ~ e + G delta  =>  delta = -sum(G e) / sum(G^2).
    for (int y = 0; y < rows; ++y) {
      float* d = disparity.ptr<float>(y);
      const float* d0 = original.ptr<float>(y);
      const auto* v = valid.ptr<std::uint8_t>(y);
      const float* pge = ge.ptr<float>(y);
      const float* pgg = gg.ptr<float>(y);
      auto* done = refined.ptr<std::uint8_t>(y);
      const auto* fz = frozen.ptr<std::uint8_t>(y);
      for (int x = 0; x < cols; ++x) {
        if (!v[x] || fz[x] || !(pgg[x] > min_gg)) continue;
        const float step = std::clamp(-pge[x] / pgg[x], -0.5f, 0.5f);
        const float next = std::clamp(d[x] + step, d0[x] - max_shift, d0[x] + max_shift);
        if (x - next < 1.0f || x - next > cols - 2.0f) continue;
        d[x] = next;
        done[x] = 255;
      }
    }
  }

  // Keep a refinement only where it explains the window better than the matcher's disparity
  // did: on real images, weak texture, gain differences between the cameras and depth edges can
  // pull the Gauss-Newton steps away, and SGM's answer is then the better one.
  residual(false);
  cv::GaussianBlur(e.mul(e), ssd_end, window, sigma);
  for (int y = 0; y < rows; ++y) {
    float* d = disparity.ptr<float>(y);
    const float* d0 = original.ptr<float>(y);
    const float* a = ssd_start.ptr<float>(y);
    const float* b = ssd_end.ptr<float>(y);
    auto* done = refined.ptr<std::uint8_t>(y);
    for (int x = 0; x < cols; ++x)
      if (done[x] && !(b[x] < a[x])) {
        d[x] = d0[x];
        done[x] = 0;
      }
  }

  SubpixelStats stats;
  double shift_sum = 0.0;
  for (int y = 0; y < rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    const float* d0 = original.ptr<float>(y);
    const auto* done = refined.ptr<std::uint8_t>(y);
    for (int x = 0; x < cols; ++x) {
      if (!std::isfinite(d0[x])) continue;
      if (done[x]) {
        ++stats.refined;
        shift_sum += std::abs(d[x] - d0[x]);
      } else {
        ++stats.skipped;
      }
    }
  }
  stats.mean_abs_shift_px = stats.refined > 0 ? shift_sum / static_cast<double>(stats.refined) : 0.0;
  return stats;
}

}  // namespace footfall::stereo
