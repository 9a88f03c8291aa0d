#pragma once
// The robot description shared by terrain (foot shrinkage), planning (reachability), autonomy
// and the simulator. Defaults are Atlas's (DESIGN.md §4, configs/robot/atlas.yaml).

#include <string>

#include "footfall/core/angles.hpp"
#include "footfall/core/config.hpp"

namespace footfall {

struct FootConfig {
  double sole_length_m = 0.25;     ///< full sole, x in the foot frame
  double sole_width_m = 0.15;
  double contact_length_m = 0.21;  ///< reduced patch the planner must keep supported
  double contact_width_m = 0.11;

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

/// Step limits, expressed for the swing foot in the frame of the stance foot (Drake's Atlas
/// defaults). "Outward" yaw turns the swing foot away from the stance foot.
struct StepLimits {
  double forward_nominal_m = 0.25;
  double forward_max_m = 0.35;
  double backward_max_m = 0.20;
  double width_min_m = 0.18;
  double width_nominal_m = 0.26;
  double width_max_m = 0.38;
  double yaw_outward_max_rad = kPi / 8;
  double yaw_inward_max_rad = 0.01;
  double step_up_max_m = 0.25;
  double step_down_max_m = 0.25;
  int max_steps_per_plan = 10;

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

struct GaitConfig {
  double swing_duration_s = 1.0;
  double double_support_duration_s = 0.4;
  double swing_height_m = 0.10;  ///< apex clearance above the higher of start and target

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

struct RobotConfig {
  std::string name = "atlas";
  FootConfig foot;
  StepLimits step;
  GaitConfig gait;

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

}  // namespace footfall
