#include "footfall/core/footstep.hpp"

#include <cmath>

#include "footfall/core/error.hpp"

namespace footfall {

std::string_view toString(Side s) { return s == Side::Left ? "left" : "right"; }

Side sideFromString(std::string_view s) {
  if (s == "left") return Side::Left;
  if (s == "right") return Side::Right;
  fail(ErrorCategory::Input, "foot side must be 'left' or 'right', got '{}'", s);
}

Eigen::Isometry3d Footstep::pose() const {
  Eigen::Vector3d z = normal.normalized();
  if (!z.allFinite() || z.z() <= 1e-6) z = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d heading(std::cos(yaw_rad), std::sin(yaw_rad), 0.0);
  Eigen::Vector3d x = (heading - heading.dot(z) * z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = position;
  return T;
}

}  // namespace footfall
