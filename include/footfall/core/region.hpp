#pragma once
// Safe footstep regions (DESIGN.md §3): a supporting plane plus half-spaces in (x, y, yaw),
// already shrunk so that any foot centre satisfying them keeps the whole contact patch on the
// surface, for every yaw in [yaw_min_rad, yaw_max_rad].

#include <string>
#include <vector>

#include <Eigen/Core>

#include "footfall/core/plane.hpp"
#include "footfall/core/polygon.hpp"

namespace footfall {

struct SafeRegion {
  int id = 0;
  Plane plane;                 ///< supporting surface (normal up)
  ConvexPolygon2 polygon;      ///< the supported convex area in xy before foot shrinkage (display)
  /// A [x y yaw]^T <= b; includes yaw_min_rad <= yaw <= yaw_max_rad.
  Eigen::Matrix<double, Eigen::Dynamic, 3> A;
  Eigen::VectorXd b;
  double yaw_min_rad = 0.0;
  double yaw_max_rad = 0.0;
  double area_m2 = 0.0;        ///< area of `polygon`
  double mean_observations = 0.0;

  /// True if a foot centred at (x, y) with heading yaw is inside the half-spaces (tolerance in
  /// the constraint's units, metres for unit-normal rows).
  bool containsFoot(double x, double y, double yaw, double tolerance = 1e-9) const;
  /// Height of the supporting plane at (x, y).
  double heightAt(double x, double y) const;
  /// Throws Error(Input) naming the region for inconsistent sizes or non-finite values.
  void validate() const;
};

struct RegionSet {
  std::string frame = "humanoid";
  std::vector<SafeRegion> regions;

  const SafeRegion* find(int id) const;
  void validate() const;
};

}  // namespace footfall
