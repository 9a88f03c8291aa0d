#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

namespace footfall {

/// Plane n·x = d with unit normal n. Terrain planes are oriented with n.z() >= 0.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;  ///< d in n·x = d

  static Plane fromPointNormal(const Eigen::Vector3d& point, const Eigen::Vector3d& normal);
  /// Plane z = a x + b y + c.
  static Plane fromSlope(double a, double b, double c);

  double signedDistance(const Eigen::Vector3d& p) const { return normal.dot(p) - offset; }
  Eigen::Vector3d project(const Eigen::Vector3d& p) const { return p - signedDistance(p) * normal; }
  /// Height of the plane above (x, y); nullopt for (near-)vertical planes.
  std::optional<double> heightAt(double x, double y) const;
  /// Angle between the normal and +z, radians in [0, pi/2] (orientation-independent).
  double tiltRad() const;
  /// Same plane with the normal flipped, if needed, so that it points up (n.z() >= 0).
  Plane orientedUp() const;
};

struct PlaneFit {
  Plane plane;
  double rms_residual_m = 0.0;   ///< RMS point-to-plane distance
  double max_residual_m = 0.0;
  std::size_t num_points = 0;
};

/// Total least-squares plane through >= 3 points (smallest eigenvector of the scatter
/// matrix), oriented up. Throws Error(Numeric) for fewer than 3 points or a degenerate
/// (collinear) set.
PlaneFit fitPlane(const std::vector<Eigen::Vector3d>& points);

}  // namespace footfall
