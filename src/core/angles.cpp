#include "footfall/core/angles.hpp"

#include <limits>

namespace footfall {

double wrapAngle(double angle_rad) {
  if (!std::isfinite(angle_rad)) return std::numeric_limits<double>::quiet_NaN();
  double wrapped = std::remainder(angle_rad, 2.0 * kPi);  // in [-pi, pi]
  if (wrapped <= -kPi) wrapped += 2.0 * kPi;
  return wrapped;
}

double angleDifference(double to_rad, double from_rad) { return wrapAngle(to_rad - from_rad); }

}  // namespace footfall
