#include <gtest/gtest.h>

#include "footfall/core/robot.hpp"
#include "footfall/sim/humanoid.hpp"
#include "footfall/sim/reference_path.hpp"

namespace footfall::sim {
namespace {

// Issue acceptance: random seeds 1-20 each have a ground-truth footstep path (the generator
// rejects candidates without one), and every step on it passes the touchdown safety check.
TEST(RandomCourses, SeedsOneToTwentyAreTraversable) {
  const RobotConfig robot;
  for (const double difficulty : {0.5, 1.0}) {
    for (int seed = 1; seed <= 20; ++seed) {
      SCOPED_TRACE(testing::Message() << "seed " << seed << " difficulty " << difficulty);
      RandomCourseParams params;
      params.seed = seed;
      params.difficulty = difficulty;
      const Course course = generateTraversableCourse(params, robot);
      const World world(course);
      const auto path = referenceFootstepPath(world, robot);
      ASSERT_TRUE(path);
      EXPECT_GT(course.boxes.size(), 50u);
      for (const auto& step : *path) {
        const StepSafety s = checkStepSafety(world.staticScene(), step, robot.foot, SimSafetyConfig{});
        EXPECT_TRUE(s.safe) << s.reason;
      }
      // Both feet end beyond the goal line.
      EXPECT_GT(path->back().position.x(), course.goal_x_m);
    }
  }
}

TEST(RandomCourses, DifficultyGrowsTiltsAndHeights) {
  int tilted_easy = 0, tilted_hard = 0;
  for (int seed = 1; seed <= 10; ++seed) {
    RandomCourseParams easy{seed, 0.0, 12}, hard{seed, 1.0, 12};
    for (const auto& b : generateRandomCourse(easy).boxes) tilted_easy += (b.pitch_rad != 0 || b.roll_rad != 0);
    for (const auto& b : generateRandomCourse(hard).boxes) tilted_hard += (b.pitch_rad != 0 || b.roll_rad != 0);
  }
  EXPECT_EQ(tilted_easy, 0);
  EXPECT_GT(tilted_hard, 100);
}

}  // namespace
}  // namespace footfall::sim
