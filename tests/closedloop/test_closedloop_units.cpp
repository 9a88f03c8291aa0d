#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "common/test_data.hpp"
#include "footfall/closedloop/perception.hpp"
#include "footfall/closedloop/sim_robot.hpp"
#include "footfall/closedloop/walk.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/pose.hpp"
#include "footfall/sim/course.hpp"
#include "footfall/sim/world.hpp"
#include "footfall/terrain/foothold.hpp"

using namespace footfall;
using namespace footfall::closedloop;

namespace {
sim::Course flatCourse() {
  return sim::courseFromYaml("footfall_course: 1\nname: unit-flat\nfloor: {height_m: 0.0}\nstart: {xy: [0, 0], yaw_deg: 0}\n"
                             "goal_x_m: 2.0\nextent: [-1, 3, -1, 1]\n",
                             "unit-flat.yaml");
}
}  // namespace

TEST(TransformHeightmap, TranslationAndYawOfASlope) {
  // z = 0.1 x on the source grid; destination frame = source moved by (0.3, -0.2, 0.05), yaw 0.2.
  auto src = Heightmap::allocate(GridGeometry::covering(-2, 2, -2, 2, 0.01));
  for (int r = 0; r < src.geometry.rows; ++r)
    for (int c = 0; c < src.geometry.cols; ++c) src.height(r, c) = static_cast<float>(0.1 * src.geometry.cellCenter(r, c).x());
  const Eigen::Isometry3d T_dst_src = poseFromXYZRPY(0.3, -0.2, 0.05, 0, 0, 0.2);
  const GridGeometry dst_grid = GridGeometry::covering(-1, 1, -1, 1, 0.02);
  const Heightmap dst = transformHeightmap(src, T_dst_src, dst_grid);
  const Eigen::Isometry3d T_src_dst = T_dst_src.inverse();
  int checked = 0;
  for (int r = 0; r < dst_grid.rows; r += 7)
    for (int c = 0; c < dst_grid.cols; c += 7) {
      ASSERT_TRUE(dst.known(r, c));
      const Eigen::Vector2d p = dst_grid.cellCenter(r, c);
      const Eigen::Vector3d q = T_src_dst * Eigen::Vector3d(p.x(), p.y(), 0);
      // Height in dst = source terrain height + the frame's vertical offset (yaw keeps z).
      EXPECT_NEAR(dst.height(r, c), 0.1 * q.x() + 0.05, 0.1 * 0.01 + 1e-5);  // nearest-cell lookup
      ++checked;
    }
  EXPECT_GT(checked, 100);
  // Outside the source grid stays unknown.
  const Heightmap far = transformHeightmap(src, poseFromXYZRPY(10, 0, 0, 0, 0, 0), dst_grid);
  EXPECT_DOUBLE_EQ(far.coverage(), 0.0);
}

TEST(StartGround, FillsOnlyUnobservedCellsNearTheStartFeetOnTheirPlane) {
  auto map = Heightmap::allocate(GridGeometry::covering(-1, 2, -1, 1, 0.01));
  // Observed: the strip x >= 0.35 (what the head camera sees past the legs), at 0.02 m.
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c)
      if (map.geometry.cellCenter(r, c).x() >= 0.35) {
        map.height(r, c) = 0.02f;
        map.observations(r, c) = 30;
      }
  autonomy::Stance start;
  start.left.position = {0.0, 0.13, 0.10};
  start.right.position = {0.0, -0.13, 0.10};
  start.left.normal = start.right.normal = Eigen::Vector3d(-std::sin(0.1), 0, std::cos(0.1));  // pitched 0.1 rad
  const int filled = fillStartGround(map, start, 0.5, 8, 0.005);
  EXPECT_GT(filled, 3000);
  int checked = 0;
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c) {
      const Eigen::Vector2d xy = map.geometry.cellCenter(r, c);
      const double d = std::min((xy - Eigen::Vector2d(0, 0.13)).norm(), (xy - Eigen::Vector2d(0, -0.13)).norm());
      if (xy.x() >= 0.35) {
        ASSERT_FLOAT_EQ(map.height(r, c), 0.02f);  // observed cells are never overwritten
        ASSERT_EQ(map.observations(r, c), 30);
      } else if (d <= 0.49) {
        ASSERT_TRUE(map.known(r, c));
        EXPECT_NEAR(map.height(r, c), 0.10 + std::tan(0.1) * xy.x(), 1e-5);  // on the feet's plane
        EXPECT_EQ(map.observations(r, c), 8);
        EXPECT_NEAR(map.variance(r, c), 0.005 * 0.005, 1e-9);
        ++checked;
      } else if (d > 0.51) {
        ASSERT_FALSE(map.known(r, c));
      }
    }
  EXPECT_GT(checked, 3000);
  EXPECT_EQ(fillStartGround(map, start, 0.0, 8, 0.005), 0);  // disabled
}

TEST(SimRobot, StepsLandWhereCommandedWithoutDriftAndTheTimelineCoversTheStep) {
  const sim::World world(flatCourse());
  RobotConfig robot;
  sim::SimConfig sim;
  sim.estimator.translation_drift_per_step_m = 0;
  sim.estimator.vertical_drift_per_step_m = 0;
  sim.estimator.yaw_drift_per_step_deg = 0;
  sim.estimator.yaw_noise_per_step_deg = 0;
  SimRobot bot(robot, sim, world, Eigen::Vector2d::Zero(), 0.0);
  const autonomy::Stance start = bot.stanceEstimate();
  EXPECT_NEAR(start.left.position.y() - start.right.position.y(), robot.step.width_nominal_m, 1e-9);
  Footstep target = start.left;
  target.position.x() += 0.25;
  const double liftoff = bot.beginStep(target, 0.0);
  EXPECT_NEAR(liftoff, robot.gait.double_support_duration_s, 0.011);
  EXPECT_NEAR(bot.touchdownTime() - liftoff, robot.gait.swing_duration_s, 0.011);
  // The stance estimate still shows the foot at liftoff until the step completes.
  EXPECT_NEAR(bot.stanceEstimate().left.position.x(), start.left.position.x(), 1e-12);
  const autonomy::StepOutcome o = bot.completeStep();
  EXPECT_TRUE(o.safe) << o.note;
  EXPECT_FALSE(o.fell);
  EXPECT_NEAR((o.landed.position - target.position).head<2>().norm(), 0.0, 1e-6);
  EXPECT_NEAR(bot.stanceEstimate().left.position.x(), target.position.x(), 1e-6);
  // Camera timeline: the head moves forward during the step and times are monotonic.
  const CameraSample a = bot.cameraAt(0.0), b = bot.cameraAt(o.touchdown_time_s);
  EXPECT_GT(b.T_world_camera.translation().x(), a.T_world_camera.translation().x() + 0.05);
  EXPECT_LE(bot.cameraAt(0.7).time_s, 0.7 + 1e-12);
  EXPECT_THROW(bot.completeStep(), Error);
}

TEST(SimRobot, DriftMovesTheEstimateNotTheWorld) {
  const sim::World world(flatCourse());
  RobotConfig robot;
  sim::SimConfig sim;
  sim.estimator.translation_drift_per_step_m = 0.05;  // exaggerated
  SimRobot bot(robot, sim, world, Eigen::Vector2d::Zero(), 0.0);
  Footstep target = bot.stanceEstimate().left;
  target.position.x() += 0.25;
  bot.beginStep(target, 0.0);
  const autonomy::StepOutcome first = bot.completeStep();  // drift was zero before the first touchdown
  EXPECT_NEAR((first.landed.position - target.position).head<2>().norm(), 0.0, 1e-6);
  EXPECT_GT(bot.driftMetres(), 0.0);
  Footstep next = bot.stanceEstimate().right;
  next.position.x() += 0.25;
  bot.beginStep(next, first.touchdown_time_s);
  const autonomy::StepOutcome second = bot.completeStep();
  // The commanded (estimate-frame) step lands displaced by the estimator's error in the world.
  EXPECT_GT((second.landed.position - next.position).head<2>().norm(), 1e-4);
  // ... but the new estimate of that foot is where the plan put it, up to the new touchdown drift.
  EXPECT_LT((bot.stanceEstimate().right.position - next.position).head<2>().norm(), 0.2);
}

TEST(RunFolder, RefusesToReplaceForeignFoldersAndReplacesEarlierRuns) {
  const auto dir = test::tempDir("runfolder");
  std::filesystem::create_directories(dir / "notes");
  std::ofstream(dir / "notes" / "mine.txt") << "keep me";
  io::RunRecord record;
  record.heightmap = Heightmap::allocate(GridGeometry::covering(0, 1, 0, 1, 0.05));
  record.metrics.course = "unit";
  EXPECT_THROW(writeRunFolder(dir / "notes", record), Error);
  EXPECT_TRUE(std::filesystem::exists(dir / "notes" / "mine.txt"));
  writeRunFolder(dir / "run", record);
  EXPECT_TRUE(std::filesystem::exists(dir / "run" / "metrics.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "run" / "report.html"));
  record.metrics.course = "second";
  writeRunFolder(dir / "run", record);  // an earlier run is replaced
  EXPECT_EQ(io::readMetrics(dir / "run" / "metrics.json").course, "second");
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
}

TEST(SimWalk, UnknownPerceptionIsAnInputError) {
  SimWalkOptions o;
  o.perception = "sonar";
  try {
    runSimWalk(flatCourse(), o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::Input);
    EXPECT_NE(std::string(e.what()).find("sonar"), std::string::npos);
  }
}

TEST(SimWalk, AMapsFolderThatHoldsFilesIsRefusedBeforeWalking) {
  const auto dir = test::tempDir("mapsdir");
  std::filesystem::create_directories(dir / "maps");
  std::ofstream(dir / "maps" / "mine.txt") << "keep me";
  SimWalkOptions o;
  o.perception = "gt";
  o.maps_dir = dir / "maps";
  try {
    runSimWalk(flatCourse(), o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::Io);
    EXPECT_NE(std::string(e.what()).find("not empty"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "maps" / "mine.txt"));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir / "maps"), std::filesystem::directory_iterator()), 1);
}

TEST(LoopStages, FootholdRefinementIsBoundOnlyWhenEnabled) {
  Config config;
  EXPECT_FALSE(makeLoopStages(config).refine) << "off by default";
  config.terrain.foothold.enabled = true;
  const autonomy::LoopStages stages = makeLoopStages(config);
  ASSERT_TRUE(stages.refine);
  // A top tilted 4 deg about x; the plan was made with a level plane 1 cm too high.
  auto map = std::make_shared<Heightmap>(Heightmap::allocate(GridGeometry::covering(0.0, 1.0, -0.5, 0.5, 0.01)));
  const double slope = std::tan(4.0 * M_PI / 180.0);
  for (int r = 0; r < map->geometry.rows; ++r)
    for (int c = 0; c < map->geometry.cols; ++c)
      map->height(r, c) = static_cast<float>(0.3 + slope * map->geometry.cellCenter(r, c).y());
  Footstep step;
  step.side = Side::Left;
  step.position = {0.5, 0.1, 0.3 + slope * 0.1 + 0.01};
  step.region_id = 3;
  FootstepPlan plan;
  plan.steps = {step};
  autonomy::PlanRequest request;
  request.map = map;
  const FootstepPlan refined = stages.refine(request, plan);
  ASSERT_EQ(refined.steps.size(), 1u);
  EXPECT_NEAR(refined.steps[0].position.z(), 0.3 + slope * 0.1, 1e-4);
  EXPECT_NEAR(refined.steps[0].normal.y(), -std::sin(4.0 * M_PI / 180.0), 1e-4);
  EXPECT_EQ(refined.steps[0].region_id, 3);
  // No map: the plan as validated.
  request.map = nullptr;
  EXPECT_EQ(stages.refine(request, plan).steps[0].position.z(), step.position.z());
}
