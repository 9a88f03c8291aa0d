#include "footfall/core/plane.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "footfall/core/error.hpp"

namespace footfall {

Plane Plane::fromPointNormal(const Eigen::Vector3d& point, const Eigen::Vector3d& normal) {
  const double n = normal.norm();
  if (!(n > 1e-12) || !point.allFinite())
    fail(ErrorCategory::Numeric, "plane normal must be finite and non-zero");
  Plane plane;
  plane.normal = normal / n;
  plane.offset = plane.normal.dot(point);
  return plane;
}

Plane Plane::fromSlope(double a, double b, double c) {
  // z = a x + b y + c  <=>  -a x - b y + z = c
  return fromPointNormal(Eigen::Vector3d(0, 0, c), Eigen::Vector3d(-a, -b, 1.0));
}

std::optional<double> Plane::heightAt(double x, double y) const {
  if (std::abs(normal.z()) < 1e-9) return std::nullopt;
  return (offset - normal.x() * x - normal.y() * y) / normal.z();
}

double Plane::tiltRad() const { return std::acos(std::clamp(std::abs(normal.z()), 0.0, 1.0)); }

Plane Plane::orientedUp() const {
  if (normal.z() >= 0.0) return *this;
  return Plane{-normal, -offset};
}

PlaneFit fitPlane(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 3) fail(ErrorCategory::Numeric, "plane fit needs at least 3 points, got {}", points.size());
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d d = p - centroid;
    scatter += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  const Eigen::Vector3d ev = eig.eigenvalues();  // ascending
  if (!(ev(1) > 1e-12 * std::max(1.0, ev(2)))) fail(ErrorCategory::Numeric, "plane fit: points are collinear");
  PlaneFit fit;
  fit.plane = Plane::fromPointNormal(centroid, eig.eigenvectors().col(0)).orientedUp();
  fit.num_points = points.size();
  double sum_sq = 0.0;
  for (const auto& p : points) {
    const double r = std::abs(fit.plane.signedDistance(p));
    sum_sq += r * r;
    fit.max_residual_m = std::max(fit.max_residual_m, r);
  }
  fit.rms_residual_m = std::sqrt(sum_sq / static_cast<double>(points.size()));
  return fit;
}

}  // namespace footfall
