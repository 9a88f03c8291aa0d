// Step-up margins (regions keep the foot clear of terrain rising above their plane) and the
// noise-aware clustering tolerances (fused cells with a height variance widen the normal
// tolerance, exact ground-truth cells keep the strict one).

#include <cmath>

#include <gtest/gtest.h>

#include "footfall/core/angles.hpp"
#include "footfall/terrain/block_field.hpp"
#include "footfall/terrain/regions.hpp"
#include "terrain/terrain_test_util.hpp"

using namespace footfall;
using namespace footfall::terrain;

namespace {

GridGeometry grid(double x0, double x1, double y0, double y1) { return GridGeometry::covering(x0, x1, y0, y1, 0.01); }

using test::block;

// Half extent along x of the 0.21 x 0.11 contact patch swept over yaw +-pi/8.
const double kSweptX = std::hypot(0.105, 0.055) * std::cos(std::atan2(0.055, 0.105) - kPi / 8);

/// Region whose plane passes through height z at (x, y), or nullptr.
const SafeRegion* regionAt(const SegmentationResult& seg, double x, double y, double z) {
  for (const auto& r : seg.regions.regions)
    if (r.polygon.contains(Eigen::Vector2d(x, y), 1e-9) && std::abs(r.heightAt(x, y) - z) < 1e-3) return &r;
  return nullptr;
}

/// Smooth bumps of +-amplitude (wavelength 0.2 m) over every known cell, as a fused map's
/// correlated height errors, with the given variance layer.
void addBumps(Heightmap& map, double amplitude_m, float variance_m2) {
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c) {
      if (!map.known(r, c)) continue;
      const Eigen::Vector2d p = map.geometry.cellCenter(r, c);
      map.height(r, c) += static_cast<float>(amplitude_m * std::sin(2 * kPi * p.x() / 0.2) * std::sin(2 * kPi * p.y() / 0.2 + 0.7));
      map.variance(r, c) = variance_m2;
      map.observations(r, c) = 30;
    }
}

}  // namespace

TEST(StepUp, RegionsKeepTheMarginFromAHigherNeighbourOnly) {
  // A block at 0.2 m meeting a 0.35 m block at x = 0.5 (ground truth: variance 0).
  BlockField field;
  field.blocks = {block(0.1, 0.5, 0.1, 0.5, 0.2), block(0.5, 0.9, 0.1, 0.5, 0.35)};
  const Heightmap map = field.rasterize(grid(0, 1.0, 0, 0.6), 0.0f, 1);
  for (double margin : {0.0, 0.01, 0.02}) {
    SCOPED_TRACE(margin);
    TerrainConfig config;
    config.step_up_margin_m = margin;
    const auto seg = segmentTerrain(map, config, FootConfig{});
    ASSERT_EQ(seg.segments.size(), 2u);
    const SafeRegion* low = regionAt(seg, 0.3, 0.3, 0.2);
    const SafeRegion* high = regionAt(seg, 0.7, 0.3, 0.35);
    ASSERT_NE(low, nullptr);
    ASSERT_NE(high, nullptr);
    // The lower top's foot centres stop `margin` before the step up (one cell per cm) ...
    EXPECT_TRUE(low->containsFoot(0.5 - margin - kSweptX, 0.3, 0.0, 1e-9));
    EXPECT_FALSE(low->containsFoot(0.5 - margin - kSweptX + 0.001, 0.3, 0.0));
    // ... and its far side (nothing higher there) reaches the block edge.
    EXPECT_TRUE(low->containsFoot(0.1 + kSweptX, 0.3, 0.0, 1e-9));
    // The higher top is bounded by a step down: no margin.
    EXPECT_TRUE(high->containsFoot(0.5 + kSweptX, 0.3, 0.0, 1e-9));
    EXPECT_EQ(test::samplePlacements(seg, map.geometry, FootConfig{}, 3000).off_segment, 0);
  }
  // A neighbour within step_up_height_m is not a step up.
  BlockField small;
  small.blocks = {block(0.1, 0.5, 0.1, 0.5, 0.2), block(0.5, 0.9, 0.1, 0.5, 0.2 + 0.005)};
  TerrainConfig config;
  config.max_plane_distance_m = 0.002;  // two segments despite the 5 mm step
  config.grow_tolerance_m = 0.002;
  const Heightmap small_map = small.rasterize(grid(0, 1.0, 0, 0.6), 0.0f, 1);
  const auto seg = segmentTerrain(small_map, config, FootConfig{});
  ASSERT_EQ(seg.segments.size(), 2u);
  const SafeRegion* low = regionAt(seg, 0.3, 0.3, 0.2);
  ASSERT_NE(low, nullptr);
  EXPECT_TRUE(low->containsFoot(0.5 - kSweptX, 0.3, 0.0, 1e-9));
}

TEST(NoiseAware, FusedTopStaysOneSegment) {
  // A 0.6 x 0.6 m top with +-2 mm bumps (local normals +-3.6 deg) as a fused map (sigma 3.2 mm,
  // the voxel quantisation of the fusion's variance): one segment with the true plane.
  BlockField field;
  field.blocks = {block(0.1, 0.7, 0.1, 0.7, 0.2)};
  Heightmap fused = field.rasterize(grid(0, 0.8, 0, 0.8));
  addBumps(fused, 0.002, 1e-5f);
  const auto seg = segmentTerrain(fused, TerrainConfig{}, FootConfig{});
  ASSERT_EQ(seg.segments.size(), 1u);
  EXPECT_GT(static_cast<double>(seg.segments[0].cells.size()), 0.95 * 3600);
  EXPECT_LT(radToDeg(std::acos(std::min(1.0, seg.segments[0].fit.plane.normal.z()))), 0.5);
  ASSERT_FALSE(seg.regions.regions.empty());
  EXPECT_NE(regionAt(seg, 0.4, 0.4, 0.2), nullptr);
}

TEST(ExactCells, ACreaseOfTwoDegreesSplitsAtTheSeamAndUnderOneDegreeMerges) {
  // Ground truth (variance 0): a flat top meeting a top rolled by 2.1 deg at the seam height
  // (random seed 6). The rolled segment may not reach more than one column past the seam (a foot
  // there would rest on a face 2.1 deg off the region's plane). Tops 0.9 deg apart (within
  // merge_normal_difference_deg) form one segment (merged across the seam), so a foot may
  // straddle them.
  for (double roll_deg : {2.1, 0.9}) {
    SCOPED_TRACE(roll_deg);
    const double t = std::tan(degToRad(roll_deg));
    BlockField field;
    Block rolled = block(0.1, 0.5, 0.1, 0.3, 0.2 + 0.1 * t, roll_deg);
    rolled.tilt_direction_rad = -kPi / 2;  // falls towards +y, meets the flat top at y = 0.3
    field.blocks = {rolled, block(0.1, 0.5, 0.3, 0.5, 0.2)};
    const Heightmap map = field.rasterize(grid(0, 0.6, 0, 0.6), 0.0f, 1);
    ASSERT_NEAR(*field.blocks[0].topPlane().heightAt(0.3, 0.3), 0.2, 1e-9);
    const auto seg = segmentTerrain(map, TerrainConfig{}, FootConfig{});
    if (roll_deg > 2.0) {
      ASSERT_EQ(seg.segments.size(), 2u);
      for (const auto& s : seg.segments) {
        EXPECT_NEAR(static_cast<double>(s.cells.size()), 800.0, 40.0);
        const bool is_rolled = s.fit.plane.normal.z() < std::cos(degToRad(1.0));
        EXPECT_LT(radToDeg(std::acos(std::min(1.0, field.blocks[is_rolled ? 0 : 1].topPlane().normal.dot(s.fit.plane.normal)))), 0.1);
      }
    } else {
      ASSERT_EQ(seg.segments.size(), 1u);
      EXPECT_EQ(seg.segments[0].cells.size(), 1600u);
    }
    EXPECT_EQ(test::samplePlacements(seg, map.geometry, FootConfig{}, 3000).off_segment, 0);
  }
}

TEST(NoiseAware, FusedFlatAndTiltedTopsStaySeparate) {
  // The widened tolerance is capped below the 15 deg tilt of the blocks.
  BlockField seam;
  seam.blocks = {block(0.1, 0.5, 0.1, 0.5, 0.2), block(0.5, 0.9, 0.1, 0.5, 0.2 + 0.2 * std::tan(degToRad(15.0)), 15.0)};
  Heightmap map = seam.rasterize(grid(0, 1.0, 0, 0.6));
  addBumps(map, 0.002, 1e-5f);
  const auto seg = segmentTerrain(map, TerrainConfig{}, FootConfig{});
  ASSERT_EQ(seg.segments.size(), 2u);
  for (const auto& s : seg.segments) {
    EXPECT_GT(static_cast<double>(s.cells.size()), 0.9 * 1600);
    const bool tilted = s.fit.plane.normal.z() < 0.99;
    const Plane truth = seam.blocks[tilted ? 1 : 0].topPlane();
    EXPECT_LT(radToDeg(std::acos(std::min(1.0, truth.normal.dot(s.fit.plane.normal)))), 1.0);
  }
  EXPECT_EQ(test::samplePlacements(seg, map.geometry, FootConfig{}, 3000).off_segment, 0);
}

TEST(ExactCells, AMergedPlaneStaysWithinOneDegreeOfEveryFace) {
  // Random seed 1: a flat top beside a top rolled by 0.9 deg that starts 3 mm higher at the
  // seam and falls away from it. The two planes agree within the merge tolerances, but their
  // joint plane rises across the seam, the other way from the rolled top, 1.1 deg off it: the
  // tops stay separate (or, merged, within 1 deg of each), judged where the foot stands.
  const double roll_deg = 0.9, t = std::tan(degToRad(roll_deg));
  BlockField field;
  Block rolled = block(0.1, 0.5, 0.3, 0.5, 0.2 + 0.0032 - 0.1 * t, roll_deg);
  rolled.tilt_direction_rad = -kPi / 2;  // falls towards +y, 3.2 mm above the flat top at y = 0.3
  field.blocks = {block(0.1, 0.5, 0.1, 0.3, 0.2), rolled};
  const Heightmap map = field.rasterize(grid(0, 0.6, 0, 0.6), 0.0f, 1);
  ASSERT_NEAR(*rolled.topPlane().heightAt(0.3, 0.3), 0.2032, 1e-9);
  const auto seg = segmentTerrain(map, TerrainConfig{}, FootConfig{});
  ASSERT_FALSE(seg.regions.regions.empty());
  RegionEvalOptions opt;
  opt.gap_tolerance_m = 0.01;
  const auto e = evaluateRegions(seg.regions, field.query(), contactPatch(FootConfig{}), opt);
  EXPECT_EQ(e.unsupported_area_m2, 0.0);
  EXPECT_LT(e.max_normal_error_deg, 1.0);
  EXPECT_LT(e.max_height_error_m, 0.005);
}

TEST(NarrowTop, IsOfferedForANarrowerYawInterval) {
  // A 0.125 m wide top (what a fused map keeps of a 15 deg tilted 0.2 m block): the 0.21 x 0.11
  // contact patch fits across it only within 2.8 deg of its axis (swept width 0.120 m; at
  // 5.6 deg 0.130 m). The region is offered for yaw +-pi/64 and every placement it allows
  // stays on the top; with min_yaw_half_range_rad = pi/32 there is none.
  BlockField field;
  field.blocks = {block(0.1, 0.6, 0.1, 0.225, 0.2)};
  const Heightmap map = field.rasterize(GridGeometry::covering(0, 0.7, 0, 0.35, 0.005), 0.0f, 1);
  const auto seg = segmentTerrain(map, TerrainConfig{}, FootConfig{});
  ASSERT_EQ(seg.segments.size(), 1u);
  ASSERT_FALSE(seg.regions.regions.empty());
  for (const auto& r : seg.regions.regions) EXPECT_NEAR(r.yaw_max_rad - r.yaw_min_rad, kPi / 32, 1e-9);
  EXPECT_TRUE(seg.regions.regions[0].containsFoot(0.35, 0.1625, 0.0, 1e-9));
  EXPECT_EQ(test::samplePlacements(seg, map.geometry, FootConfig{}, 3000).off_segment, 0);
  RegionEvalOptions opt;
  EXPECT_EQ(evaluateRegions(seg.regions, field.query(), contactPatch(FootConfig{}), opt).unsupported_area_m2, 0.0);

  TerrainConfig wider;
  wider.min_yaw_half_range_rad = kPi / 32;
  EXPECT_TRUE(segmentTerrain(map, wider, FootConfig{}).regions.regions.empty());
}

TEST(Tongues, ASegmentNarrowerThanTheFootIsDroppedNotLeftEmpty) {
  // A 0.08 x 0.40 m top (0.032 m^2, above min_segment_area_m2) is all tongue for the 0.11 m wide
  // contact patch: released, nothing regrows it, so no segment is left for it (not an empty
  // one), and the label layer names only segments that exist.
  BlockField field;
  field.blocks = {block(0.1, 0.5, 0.1, 0.18, 0.2), block(0.1, 0.5, 0.3, 0.6, 0.35)};
  const Heightmap map = field.rasterize(grid(0, 0.6, 0, 0.7), 0.0f, 1);
  const auto seg = segmentTerrain(map, TerrainConfig{}, FootConfig{});
  ASSERT_EQ(seg.segments.size(), 1u);
  EXPECT_NEAR(*seg.segments[0].fit.plane.heightAt(0.3, 0.45), 0.35, 1e-6);
  EXPECT_EQ(seg.segments[0].cells.size(), 1200u);
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c) EXPECT_LT(seg.labels(r, c), 1);
  EXPECT_EQ(test::samplePlacements(seg, map.geometry, FootConfig{}, 1000).off_segment, 0);
}

TEST(Coverage, CountsFootCentresOnOneTopNotAcrossAStep) {
  // Two 0.4 x 0.4 m tops side by side, the second 15 mm higher: two segments (a step), one region
  // each. A foot across the seam rests on two tops 15 mm apart, within the controller's 2 cm but
  // not one top: coverage counts only centres on one top, so these regions cover (nearly) all
  // of it; with the controller's tolerance for coverage the straddling centres count as
  // steppable and no region covers them.
  BlockField field;
  field.blocks = {block(0.1, 0.5, 0.1, 0.5, 0.2), block(0.5, 0.9, 0.1, 0.5, 0.215)};
  const Heightmap map = field.rasterize(grid(0, 1.0, 0, 0.6), 0.0f, 1);
  const auto seg = segmentTerrain(map, TerrainConfig{}, FootConfig{});
  ASSERT_EQ(seg.segments.size(), 2u);
  RegionEvalOptions opt;
  opt.coverage_box = Eigen::Vector4d(0.0, 1.0, 0.0, 0.6);
  opt.coverage_spacing_m = 0.01;
  opt.yaw_samples = 5;
  const auto tops = evaluateRegions(seg.regions, field.query(), contactPatch(FootConfig{}), opt);
  EXPECT_EQ(tops.unsupported_area_m2, 0.0);
  EXPECT_GT(tops.coverage, 0.95) << "(the lower top keeps the 1 cm step-up margin)";
  EXPECT_LT(tops.max_normal_error_deg, 1e-3);
  EXPECT_LT(tops.max_height_error_m, 1e-4);
  RegionEvalOptions lenient = opt;
  lenient.coverage_height_tolerance_m = 0.02;
  const auto across = evaluateRegions(seg.regions, field.query(), contactPatch(FootConfig{}), lenient);
  EXPECT_GT(across.steppable_area_m2, tops.steppable_area_m2 + 0.01);
  EXPECT_LT(across.coverage, tops.coverage - 0.1) << across.coverage;
}

// A tilted cinder block turned 0.05 rad off the heading is too narrow for the foot at every yaw
// of heading +-pi/8: besides the interval about the heading (+-pi/16) the top is offered for the
// two halves at the interval's ends, so that a foot on it can still turn out by up to pi/8 (a
// turned stance foot reaches farther diagonally, which a long step over a gap may need), and
// every placement any of them allows stays on the top.
TEST(NarrowTop, IsAlsoOfferedForTheEndsOfTheYawInterval) {
  BlockField field;
  Block b = block(0.1, 0.49, -0.095, 0.095, 0.2, 15.0);
  b.tilt_direction_rad = kPi / 2;
  b.yaw_rad = 0.05;
  field.blocks = {b};
  const Heightmap map = field.rasterize(GridGeometry::covering(-0.1, 0.7, -0.3, 0.3, 0.01), 0.0f, 1);
  const auto seg = segmentTerrain(map, TerrainConfig{}, FootConfig{});
  const double w = TerrainConfig{}.yaw_half_range_rad;
  auto offered = [&](double lo, double hi) {
    for (const auto& r : seg.regions.regions)
      if (std::abs(r.yaw_min_rad - lo) < 1e-9 && std::abs(r.yaw_max_rad - hi) < 1e-9) return true;
    return false;
  };
  EXPECT_FALSE(offered(-w, w)) << "the full interval does not fit this top";
  EXPECT_TRUE(offered(-w / 2, w / 2));
  EXPECT_TRUE(offered(-w, 0.0));
  EXPECT_TRUE(offered(0.0, w));
  bool turned_out = false;
  for (const auto& r : seg.regions.regions) turned_out = turned_out || r.containsFoot(0.3, 0.0, -0.35, 1e-9);
  EXPECT_TRUE(turned_out) << "a foot at the top's centre turned out by 0.35 rad";
  EXPECT_EQ(test::samplePlacements(seg, map.geometry, FootConfig{}, 3000).off_segment, 0);
  EXPECT_EQ(evaluateRegions(seg.regions, field.query(), contactPatch(FootConfig{}), RegionEvalOptions{}).unsupported_area_m2, 0.0);
}
