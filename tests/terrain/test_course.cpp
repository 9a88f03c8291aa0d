#include <gtest/gtest.h>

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
