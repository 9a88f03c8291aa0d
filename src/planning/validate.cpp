#include <cmath>

#include <fmt/format.h>

#include "footfall/core/angles.hpp"
#include "footfall/planning/planner.hpp"

namespace footfall::planning {

PlanValidation validatePlan(const FootstepProblem& problem, const std::vector<Footstep>& steps, const RobotConfig& robot,
                            const Heightmap* heightmap, double tol) {
  PlanValidation v;
  auto reason = [&](std::string msg) {
    v.valid = false;
    v.reasons.push_back(std::move(msg));
  };
  if (steps.empty()) {
    reason("the plan has no steps");
    return v;
  }
  const StepLimits& lim = robot.step;
  if (static_cast<int>(steps.size()) > lim.max_steps_per_plan)
    reason(fmt::format("the plan has {} steps, more than robot.step.max_steps_per_plan = {}", steps.size(), lim.max_steps_per_plan));
  // The feet before each step: the current ones, then the plan's own.
  Footstep last_left = problem.start_left, last_right = problem.start_right;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const Footstep& s = steps[i];
    const int k = static_cast<int>(i) + 1;
    if (!s.position.allFinite() || !std::isfinite(s.yaw_rad)) {
      reason(fmt::format("step {}: pose is not finite", k));
      return v;
    }
    if (i > 0 && s.side == steps[i - 1].side) reason(fmt::format("step {}: same side as step {} (sides must alternate)", k, k - 1));
    const Footstep& stance = s.side == Side::Left ? last_right : last_left;
    const Footstep& swing_from = s.side == Side::Left ? last_left : last_right;
    // Region: inside its half-spaces for its yaw, and on its plane.
    const SafeRegion* region = problem.regions.find(s.region_id);
    if (!region) {
      reason(fmt::format("step {}: region {} does not exist", k, s.region_id));
    } else {
      // Region yaw intervals may lie on another 2*pi branch than the plan's yaws.
      bool inside = false;
      for (double wrap : {0.0, 2 * kPi, -2 * kPi})
        inside = inside || region->containsFoot(s.position.x(), s.position.y(), s.yaw_rad + wrap, tol);
      if (!inside)
        reason(fmt::format("step {}: ({:.3f}, {:.3f}, yaw {:.3f}) is outside region {}", k, s.position.x(), s.position.y(), s.yaw_rad, s.region_id));
      const double dz = s.position.z() - region->heightAt(s.position.x(), s.position.y());
      if (std::abs(dz) > tol) reason(fmt::format("step {}: {:.4f} m off the plane of region {}", k, dz, s.region_id));
    }
    // Reachability in the stance foot's frame (the robot's step limits).
    const double c = std::cos(stance.yaw_rad), sn = std::sin(stance.yaw_rad);
    const Eigen::Vector3d d = s.position - stance.position;
    const double fwd = c * d.x() + sn * d.y();
    const double lat = (s.side == Side::Left ? 1.0 : -1.0) * (-sn * d.x() + c * d.y());
    if (fwd > lim.forward_max_m + tol) reason(fmt::format("step {}: {:.3f} m forward of the stance foot (max {:.3f})", k, fwd, lim.forward_max_m));
    if (fwd < -lim.backward_max_m - tol) reason(fmt::format("step {}: {:.3f} m backward of the stance foot (max {:.3f})", k, -fwd, lim.backward_max_m));
    if (lat < lim.width_min_m - tol || lat > lim.width_max_m + tol)
      reason(fmt::format("step {}: step width {:.3f} m outside [{:.3f}, {:.3f}]", k, lat, lim.width_min_m, lim.width_max_m));
    const double dyaw = angleDifference(s.yaw_rad, stance.yaw_rad);
    const double outward = s.side == Side::Left ? dyaw : -dyaw;
    if (outward > lim.yaw_outward_max_rad + tol) reason(fmt::format("step {}: turns {:.3f} rad outward (max {:.3f})", k, outward, lim.yaw_outward_max_rad));
    if (-outward > lim.yaw_inward_max_rad + tol) reason(fmt::format("step {}: turns {:.3f} rad inward (max {:.3f})", k, -outward, lim.yaw_inward_max_rad));
    if (d.z() > lim.step_up_max_m + tol) reason(fmt::format("step {}: steps up {:.3f} m (max {:.3f})", k, d.z(), lim.step_up_max_m));
    if (-d.z() > lim.step_down_max_m + tol) reason(fmt::format("step {}: steps down {:.3f} m (max {:.3f})", k, -d.z(), lim.step_down_max_m));
    // Swing path: the straight line from where the foot lifts to where it lands must stay below
    // the swing apex (swing_height_m above the higher end) by the terrain heights under it.
    if (heightmap) {
      const double apex = std::max(swing_from.position.z(), s.position.z()) + robot.gait.swing_height_m;
      const Eigen::Vector3d a = swing_from.position, b = s.position;
      const double len = (b - a).head<2>().norm();
      const int samples = std::max(2, static_cast<int>(std::ceil(len / (0.5 * heightmap->geometry.resolution_m))));
      for (int j = 1; j < samples; ++j) {
        const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(j) / samples);
        const auto h = heightmap->heightAt(p.x(), p.y());
        if (h && *h > apex) {
          reason(fmt::format("step {}: terrain at ({:.3f}, {:.3f}) is {:.3f} m high, above the swing apex {:.3f} m", k, p.x(), p.y(), *h, apex));
          break;
        }
      }
    }
    (s.side == Side::Left ? last_left : last_right) = s;
  }
  return v;
}

}  // namespace footfall::planning
