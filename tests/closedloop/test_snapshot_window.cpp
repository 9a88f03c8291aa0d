// A liftoff reads only the planning window of the map (Perception::snapshotWindow): it must be
// the same cells, with the same values, as the window cut out of the whole snapshot, including
// when the state estimate has drifted (rotated) away from the world.

#include <cmath>

#include <gtest/gtest.h>

#include "footfall/autonomy/navigation.hpp"
#include "footfall/closedloop/lidar_perception.hpp"
#include "footfall/closedloop/perception.hpp"
#include "footfall/closedloop/sim_robot.hpp"
#include "footfall/sim/course.hpp"
#include "footfall/sim/world.hpp"

using namespace footfall;
using namespace footfall::closedloop;

namespace {

sim::Course windowCourse() {
  return sim::courseFromYaml(
      "footfall_course: 1\nname: unit-window\nfloor: {height_m: 0.0}\nstart: {xy: [0, 0], yaw_deg: 0}\n"
      "goal_x_m: 2.5\nextent: [-1, 3, -1.5, 1.5]\n"
      "boxes:\n  - {center: [1.2, 0.1, 0.1], size: [0.5, 0.6, 0.2], material: block}\n",
      "unit-window.yaml");
}

// Cell-for-cell equality of the window snapshot and the crop of the whole one; returns the
// number of known cells compared.
int expectSameCells(const Heightmap& part, const Heightmap& whole, const autonomy::MapWindow& window) {
  const Heightmap crop = autonomy::cropToWindow(whole, window);
  EXPECT_EQ(part.geometry.rows, crop.geometry.rows);
  EXPECT_EQ(part.geometry.cols, crop.geometry.cols);
  EXPECT_LT((part.geometry.origin - crop.geometry.origin).norm(), 1e-9);
  if (part.geometry.rows != crop.geometry.rows || part.geometry.cols != crop.geometry.cols) return 0;
  int known = 0, mismatched = 0;
  for (int r = 0; r < crop.geometry.rows; ++r)
    for (int c = 0; c < crop.geometry.cols; ++c) {
      const bool a = std::isfinite(part.height(r, c)), b = std::isfinite(crop.height(r, c));
      if (a != b || (a && std::abs(part.height(r, c) - crop.height(r, c)) > 1e-6) ||
          part.observations(r, c) != crop.observations(r, c))
        ++mismatched;
      known += b;
    }
  EXPECT_EQ(mismatched, 0);
  return known;
}

Config driftingConfig() {
  Config config;
  config.sim.estimator.translation_drift_per_step_m = 0.03;
  config.sim.estimator.yaw_drift_per_step_deg = 2.0;
  config.sim.lidar.spin_rate_deg_s = 180.0;  // a 2 s revolution keeps the test fast
  config.sim.threads = 1;
  return config;
}

}  // namespace

TEST(SnapshotWindow, GroundTruthWindowIsTheCropOfTheWholeMapAfterDrift) {
  const sim::World world(windowCourse());
  const Config config = driftingConfig();
  SimRobot robot(config.robot, config.sim, world, Eigen::Vector2d::Zero(), 0.0);
  // Two steps, so that the estimate has drifted (and turned) away from the world.
  for (int i = 0; i < 2; ++i) {
    Footstep step = robot.stanceEstimate().foot(i == 0 ? Side::Left : Side::Right);
    step.position.x() += 0.2;
    robot.beginStep(step, 0.8 * i);
    robot.completeStep();
  }
  Profiler profiler;
  GroundTruthPerception gt(world, robot, config, profiler);
  EXPECT_EQ(gt.snapshotWindow({{0, -1}, {2, 1}}), nullptr);  // nothing seen yet
  gt.advanceTo(0.5);
  const auto whole = gt.snapshot();
  ASSERT_TRUE(whole);
  for (const autonomy::MapWindow& w : {autonomy::MapWindow{{0.1, -0.7}, {1.85, 0.64}}, autonomy::MapWindow{{-0.4, -2.0}, {0.8, 0.2}}}) {
    const auto part = gt.snapshotWindow(w);
    ASSERT_TRUE(part);
    EXPECT_GT(expectSameCells(*part, *whole, w), 10000);
  }
  // A window off the map: one unknown cell, not an error.
  const auto off = gt.snapshotWindow({{40, 40}, {41, 41}});
  ASSERT_TRUE(off);
  EXPECT_EQ(off->geometry.rows * off->geometry.cols, 1);
  EXPECT_FALSE(off->known(0, 0));
}

TEST(SnapshotWindow, LidarWindowIsTheCropOfTheWholeMap) {
  const sim::World world(windowCourse());
  const Config config = driftingConfig();
  SimRobot robot(config.robot, config.sim, world, Eigen::Vector2d::Zero(), 0.0);
  Profiler profiler;
  LidarPerception lidar(world, robot, config, profiler);
  lidar.advanceTo(lidar.warmupTime());
  const auto whole = lidar.snapshot();
  ASSERT_TRUE(whole);
  const autonomy::MapWindow w{{0.3, -0.8}, {2.2, 0.9}};
  const auto part = lidar.snapshotWindow(w);
  ASSERT_TRUE(part);
  EXPECT_GT(expectSameCells(*part, *whole, w), 5000);
}

// On the wall clock, stereo perception slower than the camera works on the newest frame and
// drops the ones that came meanwhile (as a camera driver hands them over), and publishes the map
// after each frame; on the simulated clock it consumes every frame.
TEST(StereoPerception, OnTheWallClockOnlyTheNewestFrameIsProcessed) {
  const sim::World world(windowCourse());
  for (const bool realtime : {true, false}) {
    Config config;
    config.autonomy.realtime = realtime;
    SimRobot robot(config.robot, config.sim, world, Eigen::Vector2d::Zero(), 0.0);
    Profiler profiler;
    StereoPerception stereo(world, robot, config, profiler);
    const double period = 1.0 / config.sim.camera.rate_hz;
    stereo.advanceTo(3.5 * period);  // frames 0-3 have arrived
    stereo.advanceTo(5.5 * period);  // and 4-5
    const auto processed = profiler.samples("perception_frame").size();
    if (realtime) {
      EXPECT_EQ(processed, 2u) << "frames 3 and 5";
      EXPECT_EQ(stereo.droppedFrames(), 4);
    } else {
      EXPECT_EQ(processed, 6u);
      EXPECT_EQ(stereo.droppedFrames(), 0);
    }
    const auto whole = stereo.snapshot();
    ASSERT_TRUE(whole) << "the processed frames were fused";
    EXPECT_NEAR(stereo.currentTime(), 5.5 * period, 1e-12);
    // On the wall clock a liftoff crops the map published after the last frame; on the
    // simulated clock it extracts the window from the volume: the same cells either way.
    const autonomy::MapWindow w{{-0.3, -0.6}, {1.6, 0.7}};
    const auto part = stereo.snapshotWindow(w);
    ASSERT_TRUE(part);
    EXPECT_GT(expectSameCells(*part, *whole, w), 1000);
  }
}
