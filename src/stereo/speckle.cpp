#include "footfall/stereo/speckle.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include "footfall/core/error.hpp"

namespace footfall::stereo {

cv::Mat labelDisparityComponents(const cv::Mat& disparity, double max_diff_px, std::vector<std::int64_t>* sizes) {
  if (disparity.type() != CV_32FC1) fail(ErrorCategory::Input, "speckle filter needs a CV_32FC1 disparity image");
  if (!(max_diff_px > 0)) fail(ErrorCategory::Input, "speckle filter: max_diff_px must be positive, got {}", max_diff_px);
  const int rows = disparity.rows, cols = disparity.cols;
  cv::Mat labels(rows, cols, CV_32S, cv::Scalar(0));
  std::vector<std::int64_t> size{0};
  // Pixels are pushed with their row and column so the fill needs no integer division.
  struct Pixel {
    int r, c;
  };
  std::vector<Pixel> stack;
  stack.reserve(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols) / 8 + 16);
  const float max_diff = static_cast<float>(max_diff_px);
  const cv::Mat dense = disparity.isContinuous() ? disparity : disparity.clone();
  const float* d = dense.ptr<float>(0);
  int* lab = labels.ptr<int>(0);
  int next = 0;
  for (int r0 = 0; r0 < rows; ++r0)
    for (int c0 = 0; c0 < cols; ++c0) {
      const int start = r0 * cols + c0;
      if (lab[start] != 0 || std::isnan(d[start])) continue;
      const int label = ++next;
      std::int64_t count = 0;
      lab[start] = label;
      stack.push_back({r0, c0});
      // Depth-first flood fill; every pixel is pushed once, so the stack stays bounded by the image.
      while (!stack.empty()) {
        const Pixel px = stack.back();
        stack.pop_back();
        ++count;
        const int p = px.r * cols + px.c;
        const float dp = d[p];
        auto visit = [&](int q, int qr, int qc) {
          if (lab[q] == 0 && std::abs(d[q] - dp) <= max_diff) {  // false for NaN
            lab[q] = label;
            stack.push_back({qr, qc});
          }
        };
        if (px.c > 0) visit(p - 1, px.r, px.c - 1);
        if (px.c + 1 < cols) visit(p + 1, px.r, px.c + 1);
        if (px.r > 0) visit(p - cols, px.r - 1, px.c);
        if (px.r + 1 < rows) visit(p + cols, px.r + 1, px.c);
      }
      size.push_back(count);
    }
  if (sizes) *sizes = std::move(size);
  return labels;
}

SpeckleStats removeSpeckles(cv::Mat& disparity, int min_area_px, double max_diff_px) {
  if (min_area_px < 1) fail(ErrorCategory::Input, "speckle filter: min_area_px must be >= 1, got {}", min_area_px);
  std::vector<std::int64_t> sizes;
  const cv::Mat labels = labelDisparityComponents(disparity, max_diff_px, &sizes);
  SpeckleStats s;
  s.components = static_cast<std::int64_t>(sizes.size()) - 1;
  for (std::size_t i = 1; i < sizes.size(); ++i) {
    s.valid_before += sizes[i];
    if (sizes[i] < min_area_px) {
      ++s.removed_components;
      s.removed_pixels += sizes[i];
    }
  }
  if (s.removed_components > 0) {
    constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
    for (int r = 0; r < disparity.rows; ++r) {
      float* d = disparity.ptr<float>(r);
      const int* l = labels.ptr<int>(r);
      for (int c = 0; c < disparity.cols; ++c)
        if (l[c] != 0 && sizes[static_cast<std::size_t>(l[c])] < min_area_px) d[c] = kNaN;
    }
  }
  s.valid_after = s.valid_before - s.removed_pixels;
  return s;
}

}  // namespace footfall::stereo
