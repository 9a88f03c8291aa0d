#pragma once

#include <string>

#include "footfall/core/config.hpp"

namespace footfall::planning {

/// Mixed-integer footstep planning (Deits & Tedrake 2014). Robot limits come from RobotConfig.
struct PlanningConfig {
  std::string solver = "native";       ///< native branch-and-bound; oracles: bonmin, cbc
  int rotation_segments = 8;           ///< piecewise-linear pieces of sin/cos over the yaw range
  double goal_weight = 100.0;          ///< terminal cost on the last two steps
  double step_weight = 1.0;            ///< quadratic displacement from the nominal stance
  double trim_cost = 1.0;              ///< per-step cost so fewer steps are preferred
  double time_limit_s = 0.5;           ///< return the best certified-feasible plan after this
  double mip_gap = 1e-4;               ///< relative optimality gap at which branch-and-bound stops

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

}  // namespace footfall::planning
