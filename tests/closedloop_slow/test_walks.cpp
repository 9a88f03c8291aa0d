// Closed loop in simulation: a short course walked with ground-truth perception, and the stereo
// perception pipeline (render -> SGM -> fusion) checked against ground truth.

#include <cmath>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "footfall/autonomy/navigation.hpp"
#include "footfall/closedloop/perception.hpp"
#include "footfall/closedloop/sim_robot.hpp"
#include "footfall/closedloop/walk.hpp"
#include "footfall/eval/map_error.hpp"
#include "footfall/io/heightmap_io.hpp"
#include "footfall/sim/course.hpp"
#include "footfall/sim/world.hpp"
#include "common/test_data.hpp"

using namespace footfall;
using namespace footfall::closedloop;

namespace {
// A 15 cm block step up and down on a 3 m strip: short, but every stage has work to do.
sim::Course shortCourse() {
  return sim::courseFromYaml(R"(footfall_course: 1
name: short-steps
floor: {height_m: 0.0, material: floor}
materials:
  floor: {texture: concrete, contrast: 0.5, color: [0.52, 0.52, 0.52], scale_m: 0.04}
  block: {texture: concrete, contrast: 0.6, color: [0.64, 0.64, 0.64], scale_m: 0.03}
start: {xy: [0.0, 0.0], yaw_deg: 0.0}
goal_x_m: 2.6
extent: [-0.5, 3.5, -1.0, 1.0]
boxes:
  - {center: [1.3, 0, 0.075], size: [0.8, 1.0, 0.15], material: block}
)",
                             "short-steps.yaml");
}
}  // namespace

TEST(Walk, GroundTruthPerceptionCompletesSafely) {
  SimWalkOptions o;
  o.perception = "gt";
  o.config.autonomy.max_steps = 40;
  o.maps_dir = test::tempDir("walkmaps") / "maps";
  const SimWalkOutcome out = runSimWalk(shortCourse(), o);
  const auto& m = out.record.metrics;
  EXPECT_TRUE(m.completed) << out.walk.halt_reason;
  EXPECT_EQ(m.unsafe_steps, 0);
  EXPECT_EQ(m.stops, 0);
  EXPECT_GT(m.distance_m, 2.5);
  ASSERT_TRUE(m.map_error_m);
  EXPECT_LT(std::abs(m.map_error_m->mean_m), 0.002);
  // Every step's recorded replanning exists and was accepted.
  for (const auto& s : out.record.steps) {
    ASSERT_GE(s.plan_index, 0);
    EXPECT_TRUE(out.record.replans.at(static_cast<std::size_t>(s.plan_index)).accepted);
  }
  // --save-maps: every replanning's window beside its ground truth on the same cells; with
  // ground-truth perception and no drift the two agree wherever the map is known.
  int saved = 0;
  for (std::size_t i = 0; i < out.record.replans.size(); ++i) {
    const auto stem = o.maps_dir / fmt::format("replan_{:04d}", i);
    if (!std::filesystem::exists(stem.string() + ".heightmap.yaml")) continue;
    ++saved;
    const Heightmap map = io::readHeightmap(stem.string() + ".heightmap.yaml");
    const Heightmap truth = io::readHeightmap(stem.string() + ".truth.heightmap.yaml");
    ASSERT_EQ(map.geometry.rows, truth.geometry.rows);
    ASSERT_EQ(map.geometry.cols, truth.geometry.cols);
    int known = 0, close = 0;  // cells at block edges may be one cell apart: a fraction, not all
    for (int r = 0; r < map.geometry.rows; ++r)
      for (int c = 0; c < map.geometry.cols; ++c)
        if (std::isfinite(map.height(r, c)) && std::isfinite(truth.height(r, c))) {
          ++known;
          close += std::abs(map.height(r, c) - truth.height(r, c)) < 0.005 ? 1 : 0;
        }
    EXPECT_GT(known, 100) << stem;
    EXPECT_GE(close, 0.95 * known) << stem;
  }
  EXPECT_GE(saved, m.steps);
}

// The whole pipeline closed loop: rendered stereo -> SGM -> fusion -> segmentation -> planning,
// up the block and down again, with no ground truth anywhere in the loop.
TEST(Walk, StereoPerceptionCompletesTheShortCourseSafely) {
  SimWalkOptions o;
  o.perception = "stereo";
  o.config.autonomy.max_steps = 40;
  const SimWalkOutcome out = runSimWalk(shortCourse(), o);
  const auto& m = out.record.metrics;
  EXPECT_TRUE(m.completed) << out.walk.halt_reason;
  EXPECT_EQ(m.unsafe_steps, 0);
  EXPECT_FALSE(out.walk.fell);
  EXPECT_GT(m.distance_m, 2.5);
  ASSERT_TRUE(m.map_error_m);
  EXPECT_LT(std::abs(m.map_error_m->mean_m), 0.01);
  std::printf("stereo short course: %d steps, %d stops, %.2f m, map error mean %.4f m p95 %.4f m\n", m.steps, m.stops,
              m.distance_m, m.map_error_m->mean_m, m.map_error_m->p95_m);
}

TEST(StereoPerception, FusedMapOfAStandingRobotMatchesGroundTruth) {
  const sim::World world(shortCourse());
  Config config;
  config.fusion.tracking.closed_loop = true;  // the camera tracked against the model (mode fused)
  SimRobot robot(config.robot, config.sim, world, Eigen::Vector2d::Zero(), 0.0);
  Profiler profiler;
  StereoPerception stereo(world, robot, config, profiler);
  stereo.advanceTo(1.5);  // 16 frames: past the 8-observation gate
  const auto map = stereo.snapshot();
  ASSERT_TRUE(map);
  EXPECT_GT(stereo.validDepthFraction(), 0.5);
  const Heightmap truth = sim::groundTruthHeightmap(world.staticScene(), map->geometry);
  const eval::HeightErrorStats e = eval::heightErrorStats(*map, truth);
  // Measured: see the closing figures; bounds leave room for noise across seeds.
  EXPECT_GT(e.cells, 20000u);
  EXPECT_LT(std::abs(e.mean_m), 0.02);
  EXPECT_LT(e.p95_abs_m, 0.08);
  std::printf("stereo map vs ground truth: cells %zu, mean %.4f m, std %.4f m, p95 %.4f m\n", e.cells, e.mean_m, e.std_m,
              e.p95_abs_m);
  EXPECT_EQ(profiler.stats("perception_frame").count, 16u);
  // Every frame after the first is tracked or falls back to the estimate's motion (measured: 6
  // of 15 pass the gates while the young model fills in).
  EXPECT_EQ(stereo.trackedFrames() + stereo.fallbackFrames(), 15);
  EXPECT_GE(stereo.trackedFrames(), 4);
  // Each fallback is counted under the one gate that failed.
  int by_gate = 0;
  for (const auto& [gate, count] : stereo.fallbackGates()) {
    EXPECT_FALSE(gate.empty());
    EXPECT_EQ(gate.find_first_of("0123456789"), std::string::npos) << gate;
    by_gate += count;
  }
  EXPECT_EQ(by_gate, stereo.fallbackFrames());

  // What a liftoff reads: the window's cells, identical to the same cells of the whole map.
  const autonomy::MapWindow window{{0.2, -0.6}, {1.9, 0.7}};
  const auto part = stereo.snapshotWindow(window);
  ASSERT_TRUE(part);
  const Heightmap crop = autonomy::cropToWindow(*map, window);
  ASSERT_EQ(part->geometry.rows, crop.geometry.rows);
  ASSERT_EQ(part->geometry.cols, crop.geometry.cols);
  EXPECT_LT((part->geometry.origin - crop.geometry.origin).norm(), 1e-9);
  int known = 0;
  for (int r = 0; r < crop.geometry.rows; ++r)
    for (int c = 0; c < crop.geometry.cols; ++c) {
      ASSERT_EQ(std::isfinite(part->height(r, c)), std::isfinite(crop.height(r, c))) << r << "," << c;
      if (!std::isfinite(crop.height(r, c))) continue;
      ++known;
      EXPECT_NEAR(part->height(r, c), crop.height(r, c), 1e-6);
      EXPECT_EQ(part->observations(r, c), crop.observations(r, c));
    }
  EXPECT_GT(known, crop.geometry.rows * crop.geometry.cols / 2);

  // By default the walk places the camera at the state estimate (no tracking).
  SimRobot robot2(config.robot, config.sim, world, Eigen::Vector2d::Zero(), 0.0);
  Profiler profiler2;
  StereoPerception untracked(world, robot2, Config{}, profiler2);
  untracked.advanceTo(0.5);
  EXPECT_EQ(untracked.trackedFrames() + untracked.fallbackFrames(), 0);
  EXPECT_TRUE(untracked.snapshot());
}
