#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "footfall/core/camera.hpp"
#include "footfall/fusion/frame.hpp"
#include "footfall/fusion/rim_limit.hpp"

namespace footfall::fusion {
namespace rim_limit_test {  // named: a unity build compiles it with the other fusion tests

constexpr int kW = 64, kH = 32;
constexpr float kNear = 2.0f, kFar = 2.5f;  // a top against the floor 0.5 m behind it
constexpr int kRimColumn = 29;              // columns <= 29 near, the rest far

PinholeCamera camera() { return PinholeCamera::fromFov(kW, kH, 80.0 * M_PI / 180, 45.0 * M_PI / 180); }

std::vector<float> stepImage() {
  std::vector<float> z(kW * kH);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) z[v * kW + u] = u <= kRimColumn ? kNear : kFar;
  return z;
}

RimLimitParams params(int max_gap_px = 8) {
  RimLimitParams p;
  p.min_depth_m = 0.1f;
  p.max_depth_m = 6.0f;
  p.truncation_m = 0.04f;
  p.sigma_scale = 3.0f;
  p.default_sigma_m = 0.02f;  // band 6 cm at every pixel
  p.factor = 1.0f;
  p.max_gap_px = max_gap_px;
  p.min_limit_m = 0.01f;
  return p;
}

struct Limits {
  std::vector<float> limit_m, rim_distance_px;
  float at(int u, int v) const { return limit_m[v * kW + u]; }
  float distanceAt(int u, int v) const { return rim_distance_px[v * kW + u]; }
  int rimPixels() const {
    int n = 0;
    for (float d : rim_distance_px) n += d == 0.0f;
    return n;
  }
};

Limits limitsOf(const std::vector<float>& depth, const RimLimitParams& p) {
  FusionFrame frame;
  frame.camera = camera();
  frame.depth_m = {depth.data(), kW, kH, 0};
  frame.default_sigma_m = p.default_sigma_m;
  Limits l;
  rimBehindLimits(frame, p, l.limit_m, l.rim_distance_px);
  return l;
}

TEST(RimLimit, TheNearSideOfAJumpIsLimitedByItsImageDistanceToIt) {
  const Limits l = limitsOf(stepImage(), params());
  const double f = std::min(camera().fx, camera().fy);
  for (int v = 0; v < kH; ++v) {
    EXPECT_EQ(l.distanceAt(kRimColumn, v), 0.0f) << v;
    EXPECT_GT(l.distanceAt(kRimColumn + 1, v), 0.0f) << "the far side is no rim, row " << v;
  }
  EXPECT_EQ(l.rimPixels(), kH);
  // Nine pixels from the rim: (9 + 1/2) px at 2 m, and at least one voxel right at the rim.
  EXPECT_NEAR(l.at(kRimColumn - 9, 10), 9.5 * kNear / f, 1e-5);
  EXPECT_NEAR(l.at(kRimColumn, 10), std::max(0.01, 0.5 * kNear / f), 1e-6);
  // A surface continuing without a jump is not limited.
  const std::vector<float> flat(kW * kH, kNear);
  const Limits none = limitsOf(flat, params());
  EXPECT_EQ(none.rimPixels(), 0);
  for (float x : none.limit_m) EXPECT_TRUE(std::isinf(x));
}

// Stereo depth arrives with its edges masked (a few invalid pixels on each side): the far side
// is the first valid pixel past the gap, up to rim_jump_gap_px.
TEST(RimLimit, AJumpAcrossAMaskedGapIsStillARim) {
  std::vector<float> z = stepImage();
  for (int v = 0; v < kH; ++v)
    for (int u = kRimColumn - 2; u <= kRimColumn + 3; ++u) z[v * kW + u] = NAN;  // 6 px gap
  const Limits across = limitsOf(z, params(8));
  for (int v = 0; v < kH; ++v) EXPECT_EQ(across.distanceAt(kRimColumn - 3, v), 0.0f) << v;
  EXPECT_EQ(across.rimPixels(), kH);
  const Limits too_wide = limitsOf(z, params(5));
  EXPECT_EQ(too_wide.rimPixels(), 0) << "a gap wider than rim_jump_gap_px is no jump";
}

// Single outlier pixels, farther or nearer than the surface around them by more than the band
// (stereo mismatches), are no rims: neither side of such a "jump" persists.
TEST(RimLimit, SingleOutlierPixelsAreNoRims) {
  std::vector<float> z(kW * kH, kNear);
  int outliers = 0;
  for (int v = 3; v < kH - 3; v += 5)
    for (int u = 3; u < kW - 3; u += 7) {
      z[v * kW + u] = (u + v) % 2 ? kNear + 0.5f : kNear - 0.5f;
      ++outliers;
    }
  ASSERT_GT(outliers, 40);
  const Limits l = limitsOf(z, params());
  EXPECT_EQ(l.rimPixels(), 0);
  // The real step is still found beside the same outliers.
  std::vector<float> step = stepImage();
  for (int v = 3; v < kH - 3; v += 5)
    for (int u = 3; u < kRimColumn - 3; u += 7) step[v * kW + u] = kNear - 0.5f;
  EXPECT_EQ(limitsOf(step, params()).rimPixels(), kH);
}

}  // namespace rim_limit_test
}  // namespace footfall::fusion
