#include "footfall/core/robot.hpp"

#include <cmath>

#include "footfall/core/error.hpp"

namespace footfall {
namespace {
void requirePositive(double v, const char* key) {
  if (!(std::isfinite(v) && v > 0)) fail(ErrorCategory::Config, "'{}' must be positive, got {}", key, v);
}
void requireNonNegative(double v, const char* key) {
  if (!(std::isfinite(v) && v >= 0)) fail(ErrorCategory::Config, "'{}' must be >= 0, got {}", key, v);
}
}  // namespace

void FootConfig::visitFields(ConfigVisitor& v) {
  v.field("sole_length_m", sole_length_m, "full sole length (foot x axis)");
  v.field("sole_width_m", sole_width_m, "full sole width");
  v.field("contact_length_m", contact_length_m, "contact patch that must stay supported");
  v.field("contact_width_m", contact_width_m, "contact patch width");
}

void FootConfig::validate() const {
  requirePositive(sole_length_m, "robot.foot.sole_length_m");
  requirePositive(sole_width_m, "robot.foot.sole_width_m");
  requirePositive(contact_length_m, "robot.foot.contact_length_m");
  requirePositive(contact_width_m, "robot.foot.contact_width_m");
  if (contact_length_m > sole_length_m || contact_width_m > sole_width_m)
    fail(ErrorCategory::Config, "robot.foot: contact patch {} x {} m is larger than the sole {} x {} m", contact_length_m,
         contact_width_m, sole_length_m, sole_width_m);
}

void StepLimits::visitFields(ConfigVisitor& v) {
  v.field("forward_nominal_m", forward_nominal_m, "nominal forward step");
  v.field("forward_max_m", forward_max_m, "longest forward step");
  v.field("backward_max_m", backward_max_m, "longest backward step");
  v.field("width_min_m", width_min_m, "minimum lateral foot separation");
  v.field("width_nominal_m", width_nominal_m, "nominal lateral foot separation");
  v.field("width_max_m", width_max_m, "maximum lateral foot separation");
  v.field("yaw_outward_max_rad", yaw_outward_max_rad, "largest yaw change turning away from the stance foot");
  v.field("yaw_inward_max_rad", yaw_inward_max_rad, "largest yaw change turning towards the stance foot");
  v.field("step_up_max_m", step_up_max_m, "largest rise between consecutive footholds");
  v.field("step_down_max_m", step_down_max_m, "largest drop between consecutive footholds");
  v.field("max_steps_per_plan", max_steps_per_plan, "footsteps per plan, excluding the two current feet");
}

void StepLimits::validate() const {
  requirePositive(forward_max_m, "robot.step.forward_max_m");
  requireNonNegative(forward_nominal_m, "robot.step.forward_nominal_m");
  requireNonNegative(backward_max_m, "robot.step.backward_max_m");
  requirePositive(width_min_m, "robot.step.width_min_m");
  requireNonNegative(yaw_outward_max_rad, "robot.step.yaw_outward_max_rad");
  requireNonNegative(yaw_inward_max_rad, "robot.step.yaw_inward_max_rad");
  requireNonNegative(step_up_max_m, "robot.step.step_up_max_m");
  requireNonNegative(step_down_max_m, "robot.step.step_down_max_m");
  if (forward_nominal_m > forward_max_m)
    fail(ErrorCategory::Config, "robot.step.forward_nominal_m ({}) exceeds forward_max_m ({})", forward_nominal_m, forward_max_m);
  if (!(width_min_m <= width_nominal_m && width_nominal_m <= width_max_m))
    fail(ErrorCategory::Config, "robot.step: need width_min_m <= width_nominal_m <= width_max_m, got {} / {} / {}", width_min_m,
         width_nominal_m, width_max_m);
  if (max_steps_per_plan < 1 || max_steps_per_plan > 40)
    fail(ErrorCategory::Config, "robot.step.max_steps_per_plan must be in [1, 40], got {}", max_steps_per_plan);
}

void GaitConfig::visitFields(ConfigVisitor& v) {
  v.field("swing_duration_s", swing_duration_s, "time a foot is in the air");
  v.field("double_support_duration_s", double_support_duration_s, "time both feet are down between steps");
  v.field("swing_height_m", swing_height_m, "swing apex above the higher of start and target");
}

void GaitConfig::validate() const {
  requirePositive(swing_duration_s, "robot.gait.swing_duration_s");
  requireNonNegative(double_support_duration_s, "robot.gait.double_support_duration_s");
  requireNonNegative(swing_height_m, "robot.gait.swing_height_m");
}

void RobotConfig::visitFields(ConfigVisitor& v) {
  v.field("name", name, "robot model name");
  v.section("foot", foot, "foot geometry");
  v.section("step", step, "reachability limits");
  v.section("gait", gait, "stepping timing");
}

void RobotConfig::validate() const {
  foot.validate();
  step.validate();
  gait.validate();
}

}  // namespace footfall
