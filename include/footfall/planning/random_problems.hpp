#pragma once
// Random cinder-block fields for tests and benchmarks: a start pad, rows of blocks (some tilted,
// some missing, heights varying) and a goal beyond the last row.

#include <cstdint>

#include "footfall/core/robot.hpp"
#include "footfall/planning/planner.hpp"

namespace footfall::planning {

/// The safe region of a rectangular block top: centre (x, y) at height z, size_x by size_y,
/// tilted by the plane slopes dz/dx, dz/dy; shrunk so the robot's contact patch fits for every
/// yaw in [yaw_min, yaw_max].
SafeRegion blockRegion(int id, double x, double y, double z, double size_x, double size_y, double slope_x,
                       double slope_y, double yaw_min, double yaw_max, const FootConfig& foot);

/// A seeded random problem with `num_regions` regions (start pad included) and `max_steps` steps.
FootstepProblem randomBlockProblem(std::uint64_t seed, int max_steps, int num_regions, const RobotConfig& robot);

}  // namespace footfall::planning
