#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "common/test_data.hpp"
#include "footfall/core/angles.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/pose.hpp"
#include "footfall/core/robot.hpp"
#include "footfall/sim/humanoid.hpp"
#include "footfall/sim/lidar.hpp"
#include "footfall/sim/world.hpp"

namespace footfall::sim {
namespace {

/// Floor at 0; a flat block at x = 1 (top 0.15); a block pitched 15 deg at x = 2; two flat
/// blocks at x = 3 and 3.5 (tops 0.15) with a 0.10 m gap between them.
Course handMadeCourse() {
  const std::string yaml = R"(
footfall_course: 1
name: hand-made
boxes:
  - {center: [1.0, 0.0, 0.075]}
  - {center: [2.0, 0.0, 0.2], pitch_deg: 15}
  - {center: [3.0, 0.0, 0.075], size: [0.4, 0.2, 0.15]}
  - {center: [3.5, 0.0, 0.075], size: [0.4, 0.2, 0.15]}
goal_x_m: 4.0
)";
  return courseFromYaml(yaml, "hand-made.yaml");
}

TEST(World, HeightAndNormalOnFlatTiltedAndGap) {
  const World world(handMadeCourse());
  const auto& scene = world.staticScene();
  const auto flat = surfaceAt(scene, 1.05, 0.02);
  ASSERT_TRUE(flat);
  EXPECT_NEAR(flat->height_m, 0.15, 1e-6);
  EXPECT_NEAR(flat->normal.z(), 1.0, 1e-9);
  EXPECT_EQ(flat->face->kind, SurfaceKind::Box);

  // Pitched block: top plane through centre + R (0, 0, h/2), normal R z.
  const double t = degToRad(15.0);
  const auto tilted = surfaceAt(scene, 2.0, 0.0);
  ASSERT_TRUE(tilted);
  EXPECT_NEAR(tilted->height_m, 0.2 + 0.075 / std::cos(t), 1e-5);
  EXPECT_NEAR(radToDeg(std::acos(tilted->normal.z())), 15.0, 1e-4);
  EXPECT_NEAR(tilted->normal.x(), std::sin(t), 1e-6);  // pitch about y tips the normal towards +x
  // Height changes along x with the slope -tan(t).
  const auto tilted2 = surfaceAt(scene, 2.1, 0.0);
  ASSERT_TRUE(tilted2);
  EXPECT_NEAR(tilted2->height_m - tilted->height_m, -0.1 * std::tan(t), 1e-5);

  const auto gap = surfaceAt(scene, 3.25, 0.0);
  ASSERT_TRUE(gap);
  EXPECT_NEAR(gap->height_m, 0.0, 1e-9);
  EXPECT_EQ(gap->face->kind, SurfaceKind::Floor);
}

TEST(World, SharedEdgeOfAbuttingBoxesBelongsToTheirTops) {
  // Two blocks laid edge to edge at y = 1.2 (the drc-trials layout): a column exactly on the
  // shared edge, and every sample along it, must see the tops, not the floor between them.
  const std::string yaml = R"(
footfall_course: 1
name: abutting
boxes:
  - {center: [0.8, 1.1, 0.075]}
  - {center: [0.8, 1.3, 0.075]}
  - {center: [1.2, 1.1, 0.075]}
  - {center: [1.2, 1.3, 0.075]}
goal_x_m: 2.0
)";
  const World world(courseFromYaml(yaml, "abutting.yaml"));
  const auto& scene = world.staticScene();
  for (int i = 0; i <= 700; ++i) {
    const double x = 0.65 + 0.001 * i;
    const auto s = surfaceAt(scene, x, 1.2);
    ASSERT_TRUE(s);
    EXPECT_NEAR(s->height_m, 0.15, 1e-6) << "x = " << x;
    EXPECT_EQ(s->face->kind, SurfaceKind::Box);
  }
  // A foot straddling the joint is fully supported.
  const FootSupport straddle = footSupport(scene, {1.06, 1.2}, 0.0, 0.21, 0.11, 0.01, 0.01);
  ASSERT_TRUE(straddle.valid);
  EXPECT_DOUBLE_EQ(straddle.supported_fraction, 1.0);
  EXPECT_NEAR(straddle.center_height_m, 0.15, 1e-6);
}

TEST(World, FootSupportFullHalfEdgeAndGap) {
  const World world(handMadeCourse());
  const auto& scene = world.staticScene();
  const double L = 0.21, W = 0.11;
  const FootSupport full = footSupport(scene, {1.0, 0.0}, 0.0, L, W, 0.005);
  ASSERT_TRUE(full.valid);
  EXPECT_NEAR(full.supported_fraction, 1.0, 1e-9);
  EXPECT_NEAR(full.center_height_m, 0.15, 1e-6);

  // Centre on the block's +x edge: half the foot is over the floor 15 cm below. The foot rests
  // on the block (the floor plane would cut through the block), supported about half.
  const FootSupport half = footSupport(scene, {1.2, 0.0}, 0.0, L, W, 0.005);
  ASSERT_TRUE(half.valid);
  EXPECT_NEAR(half.center_height_m, 0.15, 1e-6);
  EXPECT_NEAR(half.supported_fraction, 0.5, 0.03);
  EXPECT_EQ(half.max_penetration_m, 0.0);

  // Straddling the 0.10 m gap between two equal blocks: both tops are one plane, so the
  // support is everything but the gap: (0.21 - 0.10) / 0.21.
  const FootSupport gap = footSupport(scene, {3.25, 0.0}, 0.0, L, W, 0.005);
  ASSERT_TRUE(gap.valid);
  EXPECT_NEAR(gap.center_height_m, 0.15, 1e-6);
  EXPECT_NEAR(gap.supported_fraction, 0.11 / 0.21, 0.04);

  // Tilted block: fully supported on the 15 deg plane.
  const FootSupport tilt = footSupport(scene, {2.0, 0.0}, 0.0, L, W, 0.005);
  ASSERT_TRUE(tilt.valid);
  EXPECT_NEAR(tilt.supported_fraction, 1.0, 1e-9);
  EXPECT_NEAR(radToDeg(tilt.plane.tiltRad()), 15.0, 1e-4);
}

TEST(World, SafetyCheckOnAFootHalfOverAnEdge) {
  const World world(handMadeCourse());
  const RobotConfig robot;
  const SimSafetyConfig safety;
  Footstep step;
  step.position = {1.0, 0.0, 0.15};
  const StepSafety ok = checkStepSafety(world.staticScene(), step, robot.foot, safety);
  EXPECT_TRUE(ok.safe) << ok.reason;
  EXPECT_NEAR(ok.height_error_m, 0.0, 1e-6);

  step.position = {1.2, 0.0, 0.15};
  const StepSafety edge = checkStepSafety(world.staticScene(), step, robot.foot, safety);
  EXPECT_FALSE(edge.safe);
  EXPECT_NEAR(edge.supported_fraction, 0.5, 0.05);
  EXPECT_NE(edge.reason.find("support"), std::string::npos) << edge.reason;

  step.position = {1.0, 0.0, 0.18};  // 3 cm too high
  const StepSafety high = checkStepSafety(world.staticScene(), step, robot.foot, safety);
  EXPECT_FALSE(high.safe);
  EXPECT_NEAR(high.height_error_m, 0.03, 1e-6);
  EXPECT_NE(high.reason.find("height"), std::string::npos);

  step.position = {1.0, 0.0, 0.15};
  step.normal = Eigen::AngleAxisd(degToRad(3.0), Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitZ();
  const StepSafety tilted = checkStepSafety(world.staticScene(), step, robot.foot, safety);
  EXPECT_FALSE(tilted.safe);
  EXPECT_NEAR(radToDeg(tilted.normal_error_rad), 3.0, 1e-6);
}

TEST(World, GroundTruthHeightmapRaster) {
  const World world(handMadeCourse());
  const GridGeometry g = GridGeometry::covering(0.5, 4.0, -0.5, 0.5, 0.02);
  const Heightmap map = groundTruthHeightmap(world.staticScene(), g, 1);
  map.validate();
  EXPECT_DOUBLE_EQ(map.coverage(), 1.0);
  const auto on_block = map.geometry.cellAt(1.01, 0.01);
  ASSERT_TRUE(on_block);
  EXPECT_NEAR(map.height((*on_block)[0], (*on_block)[1]), 0.15, 1e-6);
  const auto on_floor = map.geometry.cellAt(1.51, 0.31);
  ASSERT_TRUE(on_floor);
  EXPECT_NEAR(map.height((*on_floor)[0], (*on_floor)[1]), 0.0, 1e-6);
  const auto in_gap = map.geometry.cellAt(3.25, 0.01);
  ASSERT_TRUE(in_gap);
  EXPECT_NEAR(map.height((*in_gap)[0], (*in_gap)[1]), 0.0, 1e-6);
  const auto on_tilt = map.geometry.cellAt(2.01, 0.01);
  ASSERT_TRUE(on_tilt);
  EXPECT_NEAR(std::acos(map.normal_z((*on_tilt)[0], (*on_tilt)[1])), degToRad(15.0), 1e-4);
}

TEST(World, MeshExportRoundTrip) {
  const World world(handMadeCourse());
  const TriangleMesh m = world.mesh();
  EXPECT_EQ(m.triangles.size(), 2u + 4u * 12u);
  const auto dir = test::tempDir("sim-mesh");
  writePly(dir / "gt.ply", m);
  const TriangleMesh back = readMesh(dir / "gt.ply");
  ASSERT_EQ(back.triangles.size(), m.triangles.size());
  ASSERT_EQ(back.vertices.size(), m.vertices.size());
  for (std::size_t i = 0; i < m.vertices.size(); ++i) EXPECT_EQ(back.vertices[i], m.vertices[i]);

  // A course built from that mesh alone has the same top surface.
  std::ofstream(dir / "course.yaml") << "footfall_course: 1\nname: from-mesh\nfloor: none\nmeshes:\n  - {file: gt.ply}\n";
  const World from_mesh(readCourse(dir / "course.yaml"));
  const auto s = surfaceAt(from_mesh.staticScene(), 2.05, 0.0);
  const auto r = surfaceAt(world.staticScene(), 2.05, 0.0);
  ASSERT_TRUE(s && r);
  EXPECT_NEAR(s->height_m, r->height_m, 1e-5);
  const FootSupport fs = footSupport(from_mesh.staticScene(), {3.25, 0.0}, 0.0, 0.21, 0.11, 0.005);
  EXPECT_NEAR(fs.supported_fraction, 0.11 / 0.21, 0.04);
  std::filesystem::remove_all(dir);
}

TEST(World, MovingObjectsChangeTheSceneOverTime) {
  const std::string yaml = R"(
footfall_course: 1
name: movers
movers:
  - {kind: box, size: [0.4, 0.4, 0.4], path: [[0, 1.0, 0.0, 0.2], [10, 1.0, 2.0, 0.2]]}
  - {kind: person, path: [[0, 3.0, 0.0, 0.875]], loop: false}
goal_x_m: 4
)";
  const World world(courseFromYaml(yaml, "movers.yaml"));
  const auto at0 = world.sceneAt(0.0);
  const auto at10 = world.sceneAt(10.0);
  EXPECT_NEAR(surfaceAt(*at0, 1.0, 0.0)->height_m, 0.4, 1e-6);
  EXPECT_NEAR(surfaceAt(*at10, 1.0, 0.0)->height_m, 0.0, 1e-6);
  EXPECT_NEAR(surfaceAt(*at10, 1.0, 2.0)->height_m, 0.4, 1e-6);
  EXPECT_NEAR(surfaceAt(*at0, 1.0, 1.0)->height_m, 0.0, 1e-6);
  EXPECT_NEAR(surfaceAt(*world.sceneAt(5.0), 1.0, 1.0)->height_m, 0.4, 1e-6);  // halfway
  EXPECT_NEAR(surfaceAt(*at0, 3.0, 0.0)->height_m, 1.75, 1e-6);                 // the person's head
  // The static ground truth never includes movers.
  EXPECT_NEAR(surfaceAt(world.staticScene(), 1.0, 0.0)->height_m, 0.0, 1e-9);
}

TEST(Lidar, SweepOverFlatGroundGivesAFlatHeightmap) {
  const World world(courseFromYaml("footfall_course: 1\nname: flat\ngoal_x_m: 3\n", "flat.yaml"));
  SimLidarConfig config;
  config.spin_rate_deg_s = 90.0;  // a 2 s sweep keeps the test fast
  const Eigen::Isometry3d T = poseFromXYYaw(0.0, 0.0, 0.0, 1.6);
  const auto points = simulateLidarSweep(world.staticScene(), T, config, 1);
  ASSERT_GT(points.size(), 10000u);
  const GridGeometry g = GridGeometry::covering(0.5, 2.5, -1.0, 1.0, config.heightmap_resolution_m);
  const Heightmap map = lidarHeightmap(points, g, config.hole_fill_iterations);
  EXPECT_GT(map.coverage(), 0.3);
  double sum = 0, sq = 0;
  int n = 0;
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c)
      if (std::isfinite(map.height(r, c))) {
        sum += map.height(r, c);
        sq += map.height(r, c) * map.height(r, c);
        ++n;
      }
  const double mean = sum / n, rms = std::sqrt(sq / n);
  EXPECT_NEAR(mean, 0.0, 0.005);
  EXPECT_LT(rms, 0.01);  // 1 cm range noise, partly averaged per cell
  EXPECT_GT(rms, 0.002);  // but noise is really there
  // Deterministic for the seed.
  const auto again = simulateLidarSweep(world.staticScene(), T, config, 1);
  ASSERT_EQ(again.size(), points.size());
  EXPECT_EQ(again[1234], points[1234]);
}

}  // namespace
}  // namespace footfall::sim
