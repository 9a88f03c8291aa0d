#include <cmath>

#include <gtest/gtest.h>

#include "common/config_errors.hpp"
#include "footfall/core/angles.hpp"
#include "footfall/core/error.hpp"
#include "footfall/terrain/block_field.hpp"
#include "footfall/terrain/regions.hpp"
#include "terrain/terrain_test_util.hpp"

using namespace footfall;
using namespace footfall::terrain;

namespace {

// Block edges at multiples of 1 cm meet the cell boundaries of these grids exactly.
GridGeometry grid(double x0, double x1, double y0, double y1) { return GridGeometry::covering(x0, x1, y0, y1, 0.01); }

using test::block;

SegmentationResult run(const Heightmap& map, const TerrainConfig& config = {}, RegionShape shape = RegionShape::Inner) {
  return segmentTerrain(map, config, FootConfig{}, shape);
}

const double kR = std::hypot(0.105, 0.055), kPhi = std::atan2(0.055, 0.105);
const double kSweptX = kR * std::cos(kPhi - kPi / 8), kSweptY = kR * std::sin(kPhi + kPi / 8);

}  // namespace

TEST(Segmentation, FlatBlockGivesExactlyTheBlock) {
  BlockField field;
  field.blocks = {block(0.1, 0.5, 0.1, 0.5, 0.2)};
  const Heightmap map = field.rasterize(grid(0, 0.6, 0, 0.6));
  const auto seg = run(map);
  ASSERT_EQ(seg.segments.size(), 1u);
  EXPECT_EQ(seg.segments[0].cells.size(), 1600u) << "edge cells must rejoin the segment";
  EXPECT_NEAR(seg.segments[0].fit.plane.normal.z(), 1.0, 1e-9);
  EXPECT_NEAR(seg.segments[0].fit.plane.offset, 0.2, 1e-6);
  ASSERT_EQ(seg.regions.regions.size(), 1u) << "dominant direction = heading: one yaw interval";
  const SafeRegion& r = seg.regions.regions[0];
  EXPECT_NEAR(r.area_m2, 0.16, 1e-9);
  EXPECT_NEAR(r.yaw_min_rad, -kPi / 8, 1e-12);
  EXPECT_NEAR(r.yaw_max_rad, kPi / 8, 1e-12);
  EXPECT_NEAR(r.heightAt(0.3, 0.3), 0.2, 1e-6);
  // foot centres at yaw 0: the block shrunk by the foot swept over +-pi/8
  const ConvexPolygon2 centres = footCentreSet(FootHalfspaces{r.A, r.b}, 0.0);
  EXPECT_NEAR(centres.area(), (0.4 - 2 * kSweptX) * (0.4 - 2 * kSweptY), 1e-9);
  EXPECT_TRUE(r.containsFoot(0.3, 0.3, kPi / 8));
  EXPECT_FALSE(r.containsFoot(0.3, 0.3, kPi / 8 + 0.01));
  EXPECT_TRUE(r.containsFoot(0.5 - kSweptX, 0.3, 0.0, 1e-9));
  EXPECT_FALSE(r.containsFoot(0.5 - kSweptX + 0.001, 0.3, 0.0));
  EXPECT_EQ(test::samplePlacements(seg, map.geometry, FootConfig{}, 3000).off_segment, 0);
}

TEST(Segmentation, TiltedBlockKeepsItsPlaneAndFootprint) {
  BlockField field;
  field.blocks = {block(0.1, 0.5, 0.1, 0.5, 0.2, 15.0, 0.0)};
  const Heightmap map = field.rasterize(grid(0, 0.6, 0, 0.6));
  const auto seg = run(map);
  ASSERT_EQ(seg.segments.size(), 1u);
  EXPECT_EQ(seg.segments[0].cells.size(), 1600u);
  const Plane truth = field.blocks[0].topPlane();
  EXPECT_LT(radToDeg(std::acos(std::min(1.0, truth.normal.dot(seg.segments[0].fit.plane.normal)))), 1e-4);
  ASSERT_EQ(seg.regions.regions.size(), 1u);
  EXPECT_NEAR(seg.regions.regions[0].area_m2, 0.16, 1e-9);
  EXPECT_NEAR(seg.regions.regions[0].heightAt(0.3, 0.3), 0.2, 1e-6);
  // Seen only at 30 deg (beyond the 25 deg slope filter) the same block is not steppable.
  field.blocks[0].tilt_rad = degToRad(30.0);
  EXPECT_TRUE(run(field.rasterize(map.geometry)).regions.regions.empty());
  TerrainConfig steep;
  steep.max_slope_deg = 35.0;
  EXPECT_EQ(run(field.rasterize(map.geometry), steep).segments.size(), 1u);
}

TEST(Segmentation, CrackSplitsTwoBlocksAtTheSameHeight) {
  for (bool crack_floor : {false, true}) {
    SCOPED_TRACE(crack_floor ? "crack over a floor" : "crack without bottom");
    BlockField field;
    field.blocks = {block(0.1, 0.5, 0.1, 0.5, 0.2), block(0.52, 0.92, 0.1, 0.5, 0.2)};
    if (crack_floor) field.floor_height_m = 0.0;
    const Heightmap map = field.rasterize(grid(0, 1.0, 0, 0.6));
    TerrainConfig config;
    config.remove_ground = true;
    const auto seg = run(map, config);
    ASSERT_EQ(seg.segments.size(), 2u);
    EXPECT_EQ(seg.segments[0].cells.size(), 1600u);
    EXPECT_EQ(seg.segments[1].cells.size(), 1600u);
    ASSERT_EQ(seg.regions.regions.size(), 2u);
    for (const auto& r : seg.regions.regions) EXPECT_NEAR(r.area_m2, 0.16, 1e-9);
    EXPECT_EQ(test::samplePlacements(seg, map.geometry, FootConfig{}, 3000).off_segment, 0);
  }
  // Without the crack the two blocks are one continuous surface.
  BlockField joined;
  joined.blocks = {block(0.1, 0.5, 0.1, 0.5, 0.2), block(0.5, 0.9, 0.1, 0.5, 0.2)};
  const auto seg = run(joined.rasterize(grid(0, 1.0, 0, 0.6)));
  ASSERT_EQ(seg.segments.size(), 1u);
  ASSERT_EQ(seg.regions.regions.size(), 1u);
  EXPECT_NEAR(seg.regions.regions[0].area_m2, 0.32, 1e-9);
}

TEST(Segmentation, StepAndTiltSeamsSeparateSegments) {
  // A 15 cm step: both tops are recovered cell for cell.
  BlockField step;
  step.blocks = {block(0.1, 0.5, 0.1, 0.5, 0.2), block(0.5, 0.9, 0.1, 0.5, 0.35)};
  auto seg = run(step.rasterize(grid(0, 1.0, 0, 0.6)));
  ASSERT_EQ(seg.segments.size(), 2u);
  EXPECT_EQ(seg.segments[0].cells.size(), 1600u);
  EXPECT_EQ(seg.segments[1].cells.size(), 1600u);
  // A flat block meeting a 15 deg tilted one at the same seam height: two planes. Exact cells
  // (variance 0): growth may take at most one column of the other block. Measured cells with
  // sigma 1 mm: the plane band of 4 mm + 2 sigma reaches 2.2 cm into a 15 deg face, so at most
  // two columns.
  BlockField seam;
  seam.blocks = {block(0.1, 0.5, 0.1, 0.5, 0.2), block(0.5, 0.9, 0.1, 0.5, 0.2 + 0.2 * std::tan(degToRad(15.0)), 15.0, 0.0)};
  for (float variance : {0.0f, 1e-6f}) {
    SCOPED_TRACE(variance);
    const Heightmap map = seam.rasterize(grid(0, 1.0, 0, 0.6), variance, variance == 0.0f ? 1 : 20);
    seg = run(map);
    ASSERT_EQ(seg.segments.size(), 2u);
    for (const auto& s : seg.segments) EXPECT_NEAR(static_cast<double>(s.cells.size()), 1600.0, variance == 0.0f ? 40.0 : 80.0);
    for (const auto& s : seg.segments) {
      const bool tilted = s.fit.plane.normal.z() < 0.99;
      const Plane truth = seam.blocks[tilted ? 1 : 0].topPlane();
      EXPECT_LT(radToDeg(std::acos(std::min(1.0, truth.normal.dot(s.fit.plane.normal)))), 1.0);
    }
    EXPECT_EQ(test::samplePlacements(seg, map.geometry, FootConfig{}, 3000).off_segment, 0);
  }
}

TEST(Segmentation, LShapedSegmentInnerRegionsAreSafeAndTheConvexHullIsNot) {
  // A 0.6 x 0.6 block with a 0.35 x 0.35 block standing on one corner: the lower top is an L.
  BlockField field;
  field.floor_height_m = 0.0;
  field.blocks = {block(0.1, 0.7, 0.1, 0.7, 0.2), block(0.35, 0.7, 0.35, 0.7, 0.35)};
  const Heightmap map = field.rasterize(grid(0, 0.8, 0, 0.8));
  TerrainConfig config;
  config.remove_ground = true;
  const auto inner = run(map, config);
  ASSERT_EQ(inner.segments.size(), 2u);
  int l_regions = 0;
  for (std::size_t k = 0; k < inner.regions.regions.size(); ++k)
    if (inner.segments[static_cast<std::size_t>(inner.region_segment[k])].cells.size() == 3600u - 1225u) ++l_regions;
  EXPECT_EQ(l_regions, 2) << "the two arms of the L";
  const auto st = test::samplePlacements(inner, map.geometry, FootConfig{}, 5000);
  EXPECT_GT(st.allowed, 1000);
  EXPECT_EQ(st.off_segment, 0);

  const auto hull = run(map, config, RegionShape::ConvexHull);
  const auto hs = test::samplePlacements(hull, map.geometry, FootConfig{}, 5000);
  EXPECT_GT(hs.off_segment, 50) << "the hull of the L lets feet hang over the step";

  // The same verdict against the analytic ground truth.
  RegionEvalOptions eval;
  const ConvexPolygon2 patch = contactPatch(FootConfig{});
  const auto ei = evaluateRegions(inner.regions, field.query(), patch, eval);
  const auto eh = evaluateRegions(hull.regions, field.query(), patch, eval);
  EXPECT_EQ(ei.unsupported_area_m2, 0.0);
  EXPECT_GT(eh.unsupported_fraction, 0.05);
  EXPECT_LT(ei.max_normal_error_deg, 1e-3);
  EXPECT_LT(ei.max_height_error_m, 1e-6);
}

TEST(Segmentation, ObservationAndVarianceGates) {
  BlockField field;
  field.blocks = {block(0.1, 0.9, 0.1, 0.7, 0.2)};
  Heightmap map = field.rasterize(grid(0, 1.0, 0, 0.8));
  // x < 0.3 seen twice only; a 10 x 10 cell patch with 5 cm sigma in the middle of the rest
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < 30; ++c) map.observations(r, c) = 2;
  for (int r = 35; r < 45; ++r)
    for (int c = 55; c < 65; ++c) map.variance(r, c) = 0.05f * 0.05f;
  const auto seg = run(map);
  ASSERT_EQ(seg.segments.size(), 1u);
  EXPECT_EQ(seg.segments[0].cells.size(), 60u * 60u - 100u);
  for (const auto& p : seg.segments[0].cells) {
    EXPECT_GE(p.y(), 30);
    EXPECT_FALSE(p.x() >= 35 && p.x() < 45 && p.y() >= 55 && p.y() < 65);
  }
  ASSERT_FALSE(seg.regions.regions.empty());
  for (const auto& r : seg.regions.regions) EXPECT_FALSE(r.containsFoot(0.6, 0.4, 0.0)) << "a foot over the noisy patch";
  const auto st = test::samplePlacements(seg, map.geometry, FootConfig{}, 3000);
  EXPECT_GT(st.allowed, 100);
  EXPECT_EQ(st.off_segment, 0);
}

TEST(Segmentation, GroundRemoval) {
  BlockField field;
  field.floor_height_m = 0.0;
  field.blocks = {block(0.3, 0.7, 0.3, 0.7, 0.15)};
  const Heightmap map = field.rasterize(grid(0, 1.0, 0, 1.0));
  EXPECT_EQ(run(map).segments.size(), 2u);
  TerrainConfig config;
  config.remove_ground = true;
  const auto seg = run(map, config);
  ASSERT_EQ(seg.segments.size(), 1u);
  EXPECT_NEAR(seg.segments[0].fit.plane.offset, 0.15, 1e-6);
}

TEST(Segmentation, BadInputGivesEmptyRegionsOrAClearError) {
  EXPECT_TRUE(run(Heightmap{}).regions.regions.empty());
  Heightmap unknown = Heightmap::allocate(grid(0, 1, 0, 1));
  EXPECT_TRUE(run(unknown).regions.regions.empty());
  BlockField field;
  field.blocks = {block(0, 0.03, 0, 0.03, 0.1)};
  EXPECT_TRUE(run(field.rasterize(grid(0, 0.03, 0, 0.03))).regions.regions.empty());
  Heightmap bad = Heightmap::allocate(grid(0, 1, 0, 1));
  bad.variance.resize(3, 3);
  try {
    run(bad);
    FAIL() << "a layer of the wrong size must be rejected";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::Input);
    EXPECT_NE(std::string(e.what()).find("variance"), std::string::npos);
  }
  TerrainConfig config;
  config.max_slope_deg = 95;
  EXPECT_THROW(config.validate(), Error);
  // The keys of the narrow-yaw fallback and of the merging: out of range is a config error
  // naming the key.
  const auto expectConfigError = [](const TerrainConfig& c, const std::string& key) { test::expectConfigErrorNaming(c, key); };
  TerrainConfig narrow;
  narrow.min_yaw_half_range_rad = 0.0;
  expectConfigError(narrow, "min_yaw_half_range_rad");
  narrow.min_yaw_half_range_rad = 1.0;  // wider than yaw_half_range_rad
  expectConfigError(narrow, "min_yaw_half_range_rad");
  TerrainConfig merge;
  merge.merge_normal_difference_deg = -1.0;
  expectConfigError(merge, "merge_normal_difference_deg");
  TerrainConfig cover;
  cover.min_new_area_m2 = -0.01;
  expectConfigError(cover, "min_new_area_m2");
}

TEST(Segmentation, RotatedBlockGetsItsOwnYawInterval) {
  BlockField field;
  Block b = block(-0.25, 0.25, -0.2, 0.2, 0.2);
  b.yaw_rad = degToRad(30.0);
  field.blocks = {b};
  const Heightmap map = field.rasterize(grid(-0.5, 0.5, -0.5, 0.5));
  const auto seg = run(map);
  ASSERT_EQ(seg.segments.size(), 1u);
  EXPECT_NEAR(seg.segments[0].dominant_direction_rad, degToRad(30.0), degToRad(2.0));
  ASSERT_GE(seg.regions.regions.size(), 2u);
  bool heading = false, dominant = false;
  for (const auto& r : seg.regions.regions) {
    heading |= std::abs(0.5 * (r.yaw_min_rad + r.yaw_max_rad)) < 1e-12;
    dominant |= std::abs(0.5 * (r.yaw_min_rad + r.yaw_max_rad) - seg.segments[0].dominant_direction_rad) < 1e-12;
  }
  EXPECT_TRUE(heading && dominant);
  EXPECT_EQ(test::samplePlacements(seg, map.geometry, FootConfig{}, 5000).off_segment, 0);
  RegionEvalOptions eval;
  const auto e = evaluateRegions(seg.regions, field.query(), contactPatch(FootConfig{}), eval);
  EXPECT_EQ(e.unsupported_area_m2, 0.0);
}
