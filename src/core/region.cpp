#include "footfall/core/region.hpp"

#include <cmath>
#include <set>

#include "footfall/core/error.hpp"

namespace footfall {

bool SafeRegion::containsFoot(double x, double y, double yaw, double tolerance) const {
  if (b.size() == 0) return false;
  const Eigen::Vector3d p(x, y, yaw);
  return ((A * p - b).array() <= tolerance).all();
}

double SafeRegion::heightAt(double x, double y) const {
  const auto z = plane.heightAt(x, y);
  if (!z) fail(ErrorCategory::Numeric, "region {}: supporting plane is vertical", id);
  return *z;
}

void SafeRegion::validate() const {
  if (A.rows() != b.size()) fail(ErrorCategory::Input, "region {}: A has {} rows but b has {}", id, A.rows(), b.size());
  if (b.size() == 0) fail(ErrorCategory::Input, "region {}: no half-spaces", id);
  if (!A.allFinite() || !b.allFinite()) fail(ErrorCategory::Input, "region {}: half-spaces are not finite", id);
  if (!plane.normal.allFinite() || std::abs(plane.normal.norm() - 1.0) > 1e-6 || plane.normal.z() <= 0.0)
    fail(ErrorCategory::Input, "region {}: plane normal must be a finite unit vector pointing up", id);
  if (!std::isfinite(plane.offset)) fail(ErrorCategory::Input, "region {}: plane offset is not finite", id);
  if (!(yaw_min_rad <= yaw_max_rad)) fail(ErrorCategory::Input, "region {}: yaw interval [{}, {}] is empty", id, yaw_min_rad, yaw_max_rad);
}

const SafeRegion* RegionSet::find(int id) const {
  for (const auto& r : regions)
    if (r.id == id) return &r;
  return nullptr;
}

void RegionSet::validate() const {
  std::set<int> ids;
  for (const auto& r : regions) {
    r.validate();
    if (!ids.insert(r.id).second) fail(ErrorCategory::Input, "region id {} appears twice", r.id);
  }
}

}  // namespace footfall
