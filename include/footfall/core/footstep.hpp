#pragma once
// A footstep: which foot, and where its sole centre goes (x, y, z, yaw); roll and pitch follow
// from the supporting plane of the region it was planned into (DESIGN.md §3).

#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "footfall/core/plane.hpp"

namespace footfall {

enum class Side { Left, Right };

constexpr Side opposite(Side s) { return s == Side::Left ? Side::Right : Side::Left; }
std::string_view toString(Side s);
/// "left" / "right"; throws Error(Input) otherwise.
Side sideFromString(std::string_view s);

struct Footstep {
  Side side = Side::Left;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< sole centre, humanoid frame
  double yaw_rad = 0.0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   ///< supporting surface normal
  int region_id = -1;                                  ///< -1 = not planned into a region

  /// Sole pose: x along the foot's heading projected onto the surface, z along the normal.
  Eigen::Isometry3d pose() const;
};

struct FootstepPlan {
  std::vector<Footstep> steps;  ///< in execution order, excluding the current stance
  double cost = 0.0;
  bool optimal = false;         ///< certified globally optimal by the solver
  double solve_time_ms = 0.0;
};

}  // namespace footfall
