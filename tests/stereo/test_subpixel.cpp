#include <cmath>
#include <string>
#include <utility>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "common/config_errors.hpp"
#include "footfall/core/error.hpp"
#include "footfall/stereo/config.hpp"
#include "footfall/stereo/matcher.hpp"
#include "footfall/stereo/subpixel.hpp"

namespace footfall::stereo {
namespace {

// A rectified pair of a slanted plane: disparity d(y) = d0 + slope * y, so every fractional
// disparity occurs. The right image samples the same smooth random texture at x - d, which
// is exactly the stereo correspondence L(x, y) = R(x - d(y), y).
struct SlantedPair {
  cv::Mat left, right;
  double d0 = 6.0, slope = 0.02;
  double truth(int y) const { return d0 + slope * y; }
};

SlantedPair slantedPair(int size = 256) {
  SlantedPair p;
  cv::Mat noise(size / 2, size, CV_32F);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 255.0);
  cv::Mat texture;
  cv::GaussianBlur(noise, texture, cv::Size(0, 0), 1.2);
  cv::resize(texture, texture, cv::Size(size * 2, size), 0, 0, cv::INTER_CUBIC);  // 2x oversampled in x
  cv::normalize(texture, texture, 0, 255, cv::NORM_MINMAX);
  cv::Mat map_x(size, size, CV_32F), map_y(size, size, CV_32F), map_xr(size, size, CV_32F);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      map_y.at<float>(y, x) = static_cast<float>(y);
      map_x.at<float>(y, x) = static_cast<float>(2.0 * (x + 40));
      map_xr.at<float>(y, x) = static_cast<float>(2.0 * (x + 40 + p.truth(y)));  // R(u) = T(u + d)
    }
  cv::Mat l, r;
  cv::remap(texture, l, map_x, map_y, cv::INTER_CUBIC, cv::BORDER_REFLECT);
  cv::remap(texture, r, map_xr, map_y, cv::INTER_CUBIC, cv::BORDER_REFLECT);
  l.convertTo(p.left, CV_8U);
  r.convertTo(p.right, CV_8U);
  return p;
}

struct ErrorStats {
  double rms = 0.0;
  double locking = 0.0;  ///< mean |error| of pixels whose true disparity is near a half pixel
  int n = 0;
};

ErrorStats errors(const cv::Mat& disparity, const SlantedPair& p) {
  ErrorStats s;
  double sum2 = 0.0, lock_sum = 0.0;
  int lock_n = 0;
  for (int y = 12; y < disparity.rows - 12; ++y)
    for (int x = 40; x < disparity.cols - 12; ++x) {
      const float d = disparity.at<float>(y, x);
      if (!std::isfinite(d)) continue;
      const double e = d - p.truth(y);
      sum2 += e * e;
      ++s.n;
      const double frac = p.truth(y) - std::floor(p.truth(y));
      if (std::abs(frac - 0.5) < 0.15) {
        lock_sum += std::abs(e);
        ++lock_n;
      }
    }
  s.rms = s.n ? std::sqrt(sum2 / s.n) : 0.0;
  s.locking = lock_n ? lock_sum / lock_n : 0.0;
  return s;
}

TEST(Subpixel, RemovesThePixelLockingOfSgm) {
  const SlantedPair pair = slantedPair();
  StereoConfig config;
  config.num_disparities_px = 16;
  cv::Mat disparity = makeMatcher(config)->compute(pair.left, pair.right);
  const ErrorStats before = errors(disparity, pair);
  ASSERT_GT(before.n, 20000);
  const SubpixelStats stats = refineDisparity(pair.left, pair.right, disparity);
  const ErrorStats after = errors(disparity, pair);
  EXPECT_GT(stats.refined, before.n);
  // SGM's parabola fit leaves a bias that is largest half-way between integers.
  // Measured: 0.145 -> 0.060 px RMS, 0.17 -> 0.068 px half-way between integers.
  EXPECT_LT(after.rms, 0.55 * before.rms) << "before " << before.rms << " px";
  EXPECT_LT(after.rms, 0.08);
  EXPECT_LT(after.locking, 0.55 * before.locking) << "before " << before.locking << " px";
}

TEST(Subpixel, KeepsTheMatchersValueNextToADisparityStep) {
  // A step of 3 px put into the matcher's answer at column 128: within half a window (4 px) of it
  // the window sums would mix both sides, so those pixels keep the matcher's value; away from it
  // the refinement works as before. With the guard off the pixels next to the step move.
  const SlantedPair pair = slantedPair();
  StereoConfig config;
  config.num_disparities_px = 16;
  cv::Mat input = makeMatcher(config)->compute(pair.left, pair.right);
  input.colRange(128, input.cols) += 3.0f;
  auto movedNearAndFar = [&](double edge_jump_px) {
    cv::Mat d = input.clone();
    SubpixelOptions options;
    options.edge_jump_px = edge_jump_px;
    refineDisparity(pair.left, pair.right, d, options);
    int near_moved = 0, near_n = 0, far_moved = 0, far_n = 0;
    for (int y = 12; y < d.rows - 12; ++y)
      for (int x = 60; x < 200; ++x) {
        const float a = input.at<float>(y, x), b = d.at<float>(y, x);
        if (!std::isfinite(a)) continue;
        const bool moved = b != a;
        if (x >= 124 && x < 132) {
          near_moved += moved;
          ++near_n;
        } else if (x < 110 || x >= 146) {
          far_moved += moved;
          ++far_n;
        }
      }
    return std::pair{static_cast<double>(near_moved) / near_n, static_cast<double>(far_moved) / far_n};
  };
  const auto [near_guarded, far_guarded] = movedNearAndFar(1.0);
  EXPECT_EQ(near_guarded, 0.0);
  EXPECT_GT(far_guarded, 0.8);
  const auto [near_free, far_free] = movedNearAndFar(0.0);
  EXPECT_GT(near_free, 0.5);
  EXPECT_NEAR(far_free, far_guarded, 0.05);
}

TEST(Subpixel, LeavesTexturelessAndInvalidPixelsAlone) {
  cv::Mat flat(64, 64, CV_8U, cv::Scalar(128));
  cv::Mat disparity(64, 64, CV_32F, cv::Scalar(5.0f));
  disparity.at<float>(10, 20) = std::numeric_limits<float>::quiet_NaN();
  const SubpixelStats stats = refineDisparity(flat, flat, disparity);
  EXPECT_EQ(stats.refined, 0);
  int changed = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x)
      if (!(y == 10 && x == 20) && disparity.at<float>(y, x) != 5.0f) ++changed;
  EXPECT_EQ(changed, 0);
  EXPECT_TRUE(std::isnan(disparity.at<float>(10, 20)));
}

TEST(Subpixel, RejectsBadInput) {
  cv::Mat img(32, 32, CV_8U, cv::Scalar(0)), other(32, 40, CV_8U, cv::Scalar(0));
  cv::Mat d(32, 32, CV_32F, cv::Scalar(1.0f)), d16(32, 32, CV_16S, cv::Scalar(0));
  EXPECT_THROW(refineDisparity(img, other, d), Error);
  EXPECT_THROW(refineDisparity(img, img, d16), Error);
  SubpixelOptions even;
  even.window_px = 8;
  EXPECT_THROW(refineDisparity(img, img, d, even), Error);
  SubpixelOptions negative_jump;
  negative_jump.edge_jump_px = -1.0;
  EXPECT_THROW(refineDisparity(img, img, d, negative_jump), Error);
  StereoConfig config;
  config.subpixel_edge_jump_px = -1.0;
  test::expectConfigErrorNaming(config, "subpixel_edge_jump_px");
}

}  // namespace
}  // namespace footfall::stereo
