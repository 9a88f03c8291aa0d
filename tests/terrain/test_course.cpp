#include <cmath>
#include <memory>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "footfall/core/angles.hpp"
#include "footfall/core/error.hpp"
#include "footfall/terrain/block_field.hpp"
#include "terrain/terrain_test_util.hpp"

using namespace footfall;
using namespace footfall::terrain;

namespace {
struct CourseRun {
  BlockField field;
  Heightmap map;
  SegmentationResult inner, hull;
};

CourseRun runCourse(unsigned seed) {
  CourseRun c;
  c.field = cinderBlockCourse(2.4, 1, seed);
  // origin at an odd multiple of 5 mm: cell boundaries meet the block edges
  GridGeometry g;
  g.origin = Eigen::Vector2d(-0.095, -0.495);
  g.resolution_m = 0.01;
  g.rows = 99;
  g.cols = 260;
  c.map = c.field.rasterize(g);
  TerrainConfig config;
  config.remove_ground = true;
  c.inner = segmentTerrain(c.map, config, FootConfig{});
  c.hull = segmentTerrain(c.map, config, FootConfig{}, RegionShape::ConvexHull);
  return c;
}
}  // namespace

TEST(Course, CinderBlockFieldsAreSafeCoveredAndAccurate) {
  const ConvexPolygon2 patch = contactPatch(FootConfig{});
  double hull_unsupported = 0.0;
  for (unsigned seed : {1u, 5u, 6u}) {  // tilted rows (1, 5, 6), L-shaped steps (5, 6)
    SCOPED_TRACE("seed " + std::to_string(seed));
    const CourseRun c = runCourse(seed);
    ASSERT_FALSE(c.inner.regions.regions.empty());
    // exact: every allowed placement keeps the patch on the region's own segment cells
    const auto st = test::samplePlacements(c.inner, c.map.geometry, FootConfig{}, 400, seed);
    EXPECT_GT(st.allowed, 100);
    EXPECT_EQ(st.off_segment, 0);
    // against the analytic ground truth (one cell of tolerance at the edges)
    RegionEvalOptions opt;
    opt.sample_spacing_m = 0.02;
    opt.yaw_samples = 5;
    opt.coverage_box = Eigen::Vector4d(0.0, 2.4, -0.4, 0.4);
    opt.coverage_spacing_m = 0.02;
    const auto e = evaluateRegions(c.inner.regions, c.field.query(), patch, opt);
    EXPECT_EQ(e.unsupported_area_m2, 0.0);
    EXPECT_GE(e.coverage, 0.8);
    EXPECT_LT(e.max_normal_error_deg, 1.0);
    EXPECT_LT(e.max_height_error_m, 0.005);
    RegionEvalOptions hopt = opt;
    hopt.coverage_box.setZero();
    hull_unsupported += evaluateRegions(c.hull.regions, c.field.query(), patch, hopt).unsupported_area_m2;
  }
  EXPECT_GT(hull_unsupported, 0.0) << "the convex-hull baseline puts feet over the L-shaped steps";
}

TEST(Course, ThreadCountDoesNotChangeTheResult) {
  // Row bands of the surface analysis have a fixed size and segments are merged in order, so
  // the regions are bit-identical for any number of worker threads.
  const BlockField field = cinderBlockCourse(2.4, 2, 5);
  GridGeometry g;
  g.origin = Eigen::Vector2d(-0.095, -0.495);
  g.resolution_m = 0.01;
  g.rows = 180;  // two bands of rows and a partial one
  g.cols = 260;
  const Heightmap map = field.rasterize(g);
  TerrainConfig config;
  config.threads = 1;
  const SegmentationResult one = segmentTerrain(map, config, FootConfig{});
  ASSERT_GT(one.regions.regions.size(), 5u);
  for (int threads : {2, 3}) {
    SCOPED_TRACE("threads " + std::to_string(threads));
    config.threads = threads;
    const SegmentationResult many = segmentTerrain(map, config, FootConfig{});
    EXPECT_TRUE(many.labels == one.labels);
    EXPECT_TRUE(many.surface.normal_z.cwiseEqual(one.surface.normal_z).count() +
                    (many.surface.normal_z.array().isNaN() && one.surface.normal_z.array().isNaN()).count() ==
                one.surface.normal_z.size());
    ASSERT_EQ(many.regions.regions.size(), one.regions.regions.size());
    for (std::size_t i = 0; i < one.regions.regions.size(); ++i) {
      EXPECT_EQ(many.regions.regions[i].A, one.regions.regions[i].A);
      EXPECT_EQ(many.regions.regions[i].b, one.regions.regions[i].b);
      EXPECT_EQ(many.region_segment[i], one.region_segment[i]);
    }
  }
}

// A walk's --save-maps truth is a raster, not the analytic course: judged against it, the same
// regions get the same verdicts (to the raster's one cell), and a tilt of the truth shows as the
// plane error it is.
TEST(Evaluation, ARasterTruthJudgesRegionsLikeTheAnalyticOne) {
  const ConvexPolygon2 patch = contactPatch(FootConfig{});
  const CourseRun c = runCourse(1);  // flat and 15 deg tilted rows
  auto raster = std::make_shared<Heightmap>(c.map);
  raster->normal_x = raster->normal_y = raster->normal_z = GridLayer::Constant(c.map.geometry.rows, c.map.geometry.cols, NAN);
  for (int r = 0; r < c.map.geometry.rows; ++r)
    for (int col = 0; col < c.map.geometry.cols; ++col) {
      const Eigen::Vector2d p = c.map.geometry.cellCenter(r, col);
      if (const auto s = c.field.surfaceAt(p.x(), p.y())) {
        raster->normal_x(r, col) = static_cast<float>(s->plane.normal.x());
        raster->normal_y(r, col) = static_cast<float>(s->plane.normal.y());
        raster->normal_z(r, col) = static_cast<float>(s->plane.normal.z());
      }
    }
  RegionEvalOptions opt;
  opt.sample_spacing_m = 0.02;
  opt.yaw_samples = 5;
  opt.edge_tolerance_m = opt.gap_tolerance_m = 0.01;
  opt.coverage_box = Eigen::Vector4d(0.0, 2.4, -0.4, 0.4);
  opt.coverage_spacing_m = 0.02;
  const auto analytic = evaluateRegions(c.inner.regions, c.field.query(), patch, opt);
  const auto rastered = evaluateRegions(c.inner.regions, rasterTruth(raster, 0.0, 0.02), patch, opt);
  EXPECT_EQ(rastered.unsupported_area_m2, 0.0);
  EXPECT_NEAR(rastered.coverage, analytic.coverage, 0.05);
  EXPECT_LT(rastered.max_normal_error_deg, 0.1);
  EXPECT_LT(rastered.max_height_error_m, 0.005);
  ASSERT_GT(rastered.foot_centre_area_m2, 0.1);

  // The truth's normals turned 3 deg about x: every region is 3 deg off, beyond the controller's
  // 2 deg, so nothing it allows is supported any more.
  const Eigen::AngleAxisd turn(3.0 * kPi / 180.0, Eigen::Vector3d::UnitX());
  for (int r = 0; r < raster->geometry.rows; ++r)
    for (int col = 0; col < raster->geometry.cols; ++col) {
      Eigen::Vector3d n(raster->normal_x(r, col), raster->normal_y(r, col), raster->normal_z(r, col));
      if (!n.allFinite()) continue;
      n = turn * n;
      raster->normal_x(r, col) = static_cast<float>(n.x());
      raster->normal_y(r, col) = static_cast<float>(n.y());
      raster->normal_z(r, col) = static_cast<float>(n.z());
    }
  const auto turned = evaluateRegions(c.inner.regions, rasterTruth(raster, 0.0, 0.02), patch, opt);
  EXPECT_NEAR(turned.max_normal_error_deg, 3.0, 0.2);
  EXPECT_GT(turned.unsupported_fraction, 0.99);
  EXPECT_THROW(rasterTruth(nullptr, 0.0, 0.02), Error);
}
