// Closed-loop walks in simulation (issue acceptance: a short course walked closed loop with
// stereo perception, completed with no unsafe step).

#include <gtest/gtest.h>

#include "footfall/closedloop/walk.hpp"
#include "footfall/sim/course.hpp"

using namespace footfall;
using namespace footfall::closedloop;

namespace {
// Two 15 cm block steps up and down on a 3 m strip: short, but every stage has work to do.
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

SimWalkOptions options(const std::string& perception) {
  SimWalkOptions o;
  o.perception = perception;
  o.config.autonomy.max_steps = 40;
  return o;
}
}  // namespace

TEST(Walk, GroundTruthPerceptionCompletesSafely) {
  const SimWalkOutcome out = runSimWalk(shortCourse(), options("gt"));
  const auto& m = out.record.metrics;
  EXPECT_TRUE(m.completed) << out.walk.halt_reason;
  EXPECT_EQ(m.unsafe_steps, 0);
  EXPECT_EQ(m.stops, 0);
  EXPECT_GT(m.distance_m, 2.5);
  ASSERT_TRUE(m.map_error_m);
  EXPECT_LT(std::abs(m.map_error_m->mean_m), 0.002);
}

TEST(Walk, StereoPerceptionCompletesSafely) {
  const SimWalkOutcome out = runSimWalk(shortCourse(), options("stereo"));
  const auto& m = out.record.metrics;
  EXPECT_TRUE(m.completed) << out.walk.halt_reason;
  EXPECT_EQ(m.unsafe_steps, 0);
  EXPECT_EQ(m.stops, 0);
  ASSERT_TRUE(m.map_error_m);
  EXPECT_LT(std::abs(m.map_error_m->mean_m), 0.02);
  EXPECT_LT(m.map_error_m->std_m, 0.03);
}
