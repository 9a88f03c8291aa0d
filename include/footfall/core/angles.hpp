#pragma once

#include <cmath>
#include <numbers>

namespace footfall {

constexpr double kPi = std::numbers::pi;

constexpr double degToRad(double deg) { return deg * kPi / 180.0; }
constexpr double radToDeg(double rad) { return rad * 180.0 / kPi; }

/// Wraps an angle into (-pi, pi]. Exact for any finite input (uses std::remainder, so huge
/// angles do not accumulate the error of repeated 2*pi subtraction); NaN and inf give NaN.
double wrapAngle(double angle_rad);

/// Smallest signed rotation from `from_rad` to `to_rad`, in (-pi, pi].
double angleDifference(double to_rad, double from_rad);

}  // namespace footfall
