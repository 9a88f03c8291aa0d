// The LIDAR perception of the closed loop: a standing robot's head laser maps the floor and a
// block in front of it, registered in the state estimator's frame, without its own legs.

#include <cmath>

#include <gtest/gtest.h>

#include "footfall/closedloop/lidar_perception.hpp"
#include "footfall/closedloop/sim_robot.hpp"
#include "footfall/core/error.hpp"
#include "footfall/sim/course.hpp"
#include "footfall/sim/world.hpp"

using namespace footfall;
using namespace footfall::closedloop;

namespace {

sim::Course blockCourse() {
  return sim::courseFromYaml(
      "footfall_course: 1\nname: unit-block\nfloor: {height_m: 0.0}\nstart: {xy: [0, 0], yaw_deg: 0}\n"
      "goal_x_m: 2.5\nextent: [-1, 3, -1.5, 1.5]\n"
      "boxes:\n  - {center: [1.6, 0, 0.1], size: [0.6, 0.8, 0.2], material: block}\n",
      "unit-block.yaml");
}

struct Stats {
  double mean = 0, rms = 0, max_abs = 0;
  int n = 0;
};

Stats errorsWhere(const Heightmap& map, double truth, auto&& inside) {
  Stats s;
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c) {
      const Eigen::Vector2d p = map.geometry.cellCenter(r, c);
      if (!inside(p) || !std::isfinite(map.height(r, c))) continue;
      const double e = map.height(r, c) - truth;
      s.mean += e;
      s.rms += e * e;
      s.max_abs = std::max(s.max_abs, std::abs(e));
      ++s.n;
    }
  if (s.n) {
    s.mean /= s.n;
    s.rms = std::sqrt(s.rms / s.n);
  }
  return s;
}

}  // namespace

TEST(LidarPerception, StandingRobotMapsFloorAndBlockInItsEstimateFrame) {
  const sim::World world(blockCourse());
  Config config;
  config.sim.estimator.translation_drift_per_step_m = 0;
  config.sim.estimator.vertical_drift_per_step_m = 0;
  config.sim.estimator.yaw_drift_per_step_deg = 0;
  config.sim.estimator.yaw_noise_per_step_deg = 0;
  config.sim.lidar.spin_rate_deg_s = 90.0;  // a 4 s revolution keeps the test fast
  config.sim.threads = 1;
  SimRobot robot(config.robot, config.sim, world, Eigen::Vector2d::Zero(), 0.0);
  Profiler profiler;
  LidarPerception lidar(world, robot, config, profiler);
  EXPECT_EQ(lidar.snapshot(), nullptr);  // nothing scanned yet
  EXPECT_NEAR(lidar.warmupTime(), 4.0, 1e-9);

  lidar.advanceTo(lidar.warmupTime());
  EXPECT_NEAR(lidar.currentTime(), 4.0, 1e-12);
  EXPECT_GT(lidar.pointCount(), 10000);  // returns inside the course extent
  const auto map = lidar.snapshot();
  ASSERT_NE(map, nullptr);
  EXPECT_EQ(map->frame, "humanoid");

  // Block top, cells more than 3 cm (two accumulator cells) inside its edges.
  const Stats top = errorsWhere(*map, 0.2, [](const Eigen::Vector2d& p) {
    return std::abs(p.x() - 1.6) < 0.27 && std::abs(p.y()) < 0.37;
  });
  EXPECT_GT(top.n, 1500);  // most of the 0.54 x 0.74 m inner top
  EXPECT_NEAR(top.mean, 0.0, 0.003);
  EXPECT_LT(top.rms, 0.006);      // 1 cm range noise averaged over a cell's returns
  EXPECT_LT(top.max_abs, 0.04);   // cells with a single return: a 4 sigma bound
  // Floor between the feet and the block, away from the legs and the block's foot.
  const Stats floor = errorsWhere(*map, 0.0, [](const Eigen::Vector2d& p) {
    return p.x() > 0.5 && p.x() < 1.2 && std::abs(p.y()) < 0.6;
  });
  EXPECT_GT(floor.n, 2000);
  EXPECT_NEAR(floor.mean, 0.0, 0.003);
  EXPECT_LT(floor.rms, 0.006);
  EXPECT_LT(floor.max_abs, 0.04);
  // No trace of the legs: near the feet nothing stands above the floor.
  const Stats feet = errorsWhere(*map, 0.0, [](const Eigen::Vector2d& p) { return p.norm() < 0.35; });
  EXPECT_LT(feet.max_abs, 0.03);
  // Where the block's side meets the floor the cells mix heights; the variance layer shows it.
  const auto edge = map->geometry.cellAt(1.3, 0.0);
  ASSERT_TRUE(edge);
  EXPECT_GT(map->variance((*edge)[0], (*edge)[1]), 1e-3);

  // Deterministic for the seed.
  LidarPerception again(world, robot, config, profiler);
  again.advanceTo(2.0);
  again.advanceTo(4.0);  // in two calls: the same lines
  EXPECT_EQ(again.pointCount(), lidar.pointCount());
}

TEST(LidarPerception, InvalidLaserSettingsAreConfigErrors) {
  const sim::World world(blockCourse());
  Config config;
  SimRobot robot(config.robot, config.sim, world, Eigen::Vector2d::Zero(), 0.0);
  Profiler profiler;
  config.sim.lidar.map_fit_half_width_cells = 11;
  try {
    LidarPerception lidar(world, robot, config, profiler);
    FAIL() << "a fit window of 23 x 23 cells was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::Config);
    EXPECT_NE(std::string(e.what()).find("map_fit_half_width_cells"), std::string::npos) << e.what();
  }
  config.sim.lidar.map_fit_half_width_cells = 1;
  config.sim.lidar.spin_rate_deg_s = 0.0;
  EXPECT_THROW(LidarPerception(world, robot, config, profiler), Error);
}
