#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/config_errors.hpp"
#include "footfall/core/error.hpp"
#include "footfall/fusion/config.hpp"
#include "footfall/fusion/frame.hpp"

namespace footfall::fusion {
namespace {

constexpr int kW = 40, kH = 20;
constexpr double kFocalBaseline = 21.35;  // 305 px x 7 cm, the simulator's head camera

/// Columns u < 20 at 1.0 m (the nearer, foreground side), the rest at 1.2 m: a 3.6 px
/// disparity step between columns 19 and 20.
std::vector<float> stepImage() {
  std::vector<float> z(kW * kH);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) z[v * kW + u] = u < 20 ? 1.0f : 1.2f;
  return z;
}

std::vector<int> droppedColumns(const std::vector<float>& z, int row) {
  std::vector<int> cols;
  for (int u = 0; u < kW; ++u)
    if (std::isnan(z[row * kW + u])) cols.push_back(u);
  return cols;
}

TEST(DepthEdges, TheNearSideOfAStepLosesMoreThanTheFarSide) {
  // Stereo fattening gives background pixels the foreground's disparity: the wrong ones lie on
  // the near side of the step as matched, so that side is dropped within 3 px, the far side
  // within 1 px.
  std::vector<float> z = stepImage(), sigma(z.size(), 0.01f);
  const int dropped = maskDepthEdges(z.data(), sigma.data(), kW, kH, kW, 3, 0.7, kFocalBaseline, 1);
  EXPECT_EQ(droppedColumns(z, 10), (std::vector<int>{16, 17, 18, 19, 20, 21}));
  EXPECT_EQ(dropped, 6 * kH);
  EXPECT_TRUE(std::isnan(sigma[10 * kW + 16]));
  EXPECT_FALSE(std::isnan(sigma[10 * kW + 22]));
  // Symmetric, as before the background radius existed (negative = same as radius_px).
  z = stepImage();
  maskDepthEdges(z.data(), nullptr, kW, kH, kW, 3, 0.7, kFocalBaseline);
  EXPECT_EQ(droppedColumns(z, 10), (std::vector<int>{16, 17, 18, 19, 20, 21, 22, 23}));
  // Only the far side's disk (the near side's radius 0): it reaches across the step.
  z = stepImage();
  maskDepthEdges(z.data(), nullptr, kW, kH, kW, 0, 0.7, kFocalBaseline, 2);
  EXPECT_EQ(droppedColumns(z, 10), (std::vector<int>{18, 19, 20, 21, 22}));
  // Without a far-side radius the far side keeps every pixel.
  z = stepImage();
  maskDepthEdges(z.data(), nullptr, kW, kH, kW, 3, 0.7, kFocalBaseline, 0);
  EXPECT_EQ(droppedColumns(z, 10), (std::vector<int>{16, 17, 18, 19}));
}

TEST(DepthEdges, SmallStepsAndSlopesBelowTheJumpStay) {
  // A floor seen from a pitched camera changes by well under 0.1 px of disparity per pixel; a
  // step of 0.5 px is below the 0.7 px threshold.
  std::vector<float> z(kW * kH);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) z[v * kW + u] = static_cast<float>(kFocalBaseline / (20.0 - 0.05 * v + (u < 20 ? 0.5 : 0.0)));
  EXPECT_EQ(maskDepthEdges(z.data(), nullptr, kW, kH, kW, 3, 0.7, kFocalBaseline, 1), 0);
  // The same step at 0.9 px is an edge.
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) z[v * kW + u] = static_cast<float>(kFocalBaseline / (20.0 + (u < 20 ? 0.9 : 0.0)));
  EXPECT_GT(maskDepthEdges(z.data(), nullptr, kW, kH, kW, 3, 0.7, kFocalBaseline, 1), 0);
}

TEST(DepthEdges, ASmearedEdgeIsCaughtOverASpan) {
  // A rim at 20 px of disparity (1.07 m) over a floor at 18.5 px, the matcher's ramp between
  // them over columns 18-23: 0.25 px per pixel, each step below the 0.7 px jump.
  auto smear = [] {
    std::vector<float> z(kW * kH);
    for (int v = 0; v < kH; ++v)
      for (int u = 0; u < kW; ++u) {
        const double d = u < 18 ? 20.0 : u > 23 ? 18.5 : 20.0 - 0.25 * (u - 17);
        z[v * kW + u] = static_cast<float>(kFocalBaseline / d);
      }
    return z;
  };
  std::vector<float> z = smear();
  EXPECT_EQ(maskDepthEdges(z.data(), nullptr, kW, kH, kW, 3, 0.7, kFocalBaseline, 3), 0) << "neighbour steps alone miss it";
  z = smear();
  maskDepthEdges(z.data(), nullptr, kW, kH, kW, 3, 0.7, kFocalBaseline, 3, 4, 0.9);
  for (int u = 18; u <= 23; ++u) EXPECT_TRUE(std::isnan(z[10 * kW + u])) << "ramp pixel " << u << " kept";
  EXPECT_FALSE(std::isnan(z[10 * kW + 5]));   // the rim away from the edge stays
  EXPECT_FALSE(std::isnan(z[10 * kW + 35]));  // and the floor
  // A plane with a steep but real disparity gradient (0.1 px per pixel, ten times the floor's)
  // keeps every pixel.
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) z[v * kW + u] = static_cast<float>(kFocalBaseline / (20.0 - 0.1 * u + 0.05 * v));
  EXPECT_EQ(maskDepthEdges(z.data(), nullptr, kW, kH, kW, 3, 0.7, kFocalBaseline, 3, 4, 0.9), 0);
  // A non-positive span jump is an input error.
  EXPECT_THROW(maskDepthEdges(z.data(), nullptr, kW, kH, kW, 3, 0.7, kFocalBaseline, 3, 4, 0.0), Error);
}

TEST(DepthEdges, PixelsNextToAHoleUseTheNearRadius) {
  std::vector<float> z(kW * kH, 1.0f);
  z[10 * kW + 20] = std::numeric_limits<float>::quiet_NaN();
  const int dropped = maskDepthEdges(z.data(), nullptr, kW, kH, kW, 2, 0.7, kFocalBaseline, 0);
  // The hole's four neighbours are edge pixels, each dropping a disk of radius 2.
  EXPECT_GT(dropped, 12);
  EXPECT_TRUE(std::isnan(z[10 * kW + 23]));
  EXPECT_FALSE(std::isnan(z[10 * kW + 24]));
}

TEST(DepthEdges, BadArgumentsAreInputErrors) {
  std::vector<float> z = stepImage();
  EXPECT_THROW(maskDepthEdges(z.data(), nullptr, kW, kH, kW, 3, 0.7, 0.0, 1), Error);
  EXPECT_THROW(maskDepthEdges(z.data(), nullptr, kW, kH, kW - 1, 3, 0.7, kFocalBaseline, 1), Error);
  EXPECT_EQ(maskDepthEdges(z.data(), nullptr, kW, kH, kW, 0, 0.7, kFocalBaseline, 0), 0);
}

TEST(DepthEdges, OutOfRangeKeysAreConfigErrorsNamingTheKey) {
  const auto expectConfigError = [](const FusionConfig& c, const std::string& key) { test::expectConfigErrorNaming(c, key); };
  FusionConfig c;
  c.stereo_edge_mask_background_px = -1;
  expectConfigError(c, "stereo_edge_mask_background_px");
  c = FusionConfig{};
  c.stereo_edge_mask_background_px = 33;
  expectConfigError(c, "stereo_edge_mask_background_px");
  c = FusionConfig{};
  c.heightmap_max_crossing_step_voxels = -1.0;
  expectConfigError(c, "heightmap_max_crossing_step_voxels");
  c.heightmap_max_crossing_step_voxels = std::numeric_limits<double>::quiet_NaN();
  expectConfigError(c, "heightmap_max_crossing_step_voxels");
  c.heightmap_max_crossing_step_voxels = 0.0;  // off
  EXPECT_NO_THROW(c.validate());
  c = FusionConfig{};
  c.heightmap_min_seen_frames = -1;
  expectConfigError(c, "heightmap_min_seen_frames");
  c.heightmap_min_seen_frames = 3;
  EXPECT_NO_THROW(c.validate());
  c = FusionConfig{};
  c.stereo_edge_span_px = 33;
  expectConfigError(c, "stereo_edge_span_px");
  c = FusionConfig{};
  c.stereo_edge_span_jump_px = 0.0;
  expectConfigError(c, "stereo_edge_span_jump_px");
  c = FusionConfig{};
  c.stereo_edge_span_px = 0;  // off
  EXPECT_NO_THROW(c.validate());
}

}  // namespace
}  // namespace footfall::fusion
