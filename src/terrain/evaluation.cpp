#include "footfall/terrain/evaluation.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "footfall/core/angles.hpp"
#include "footfall/core/error.hpp"
#include "footfall/terrain/regions.hpp"

namespace footfall::terrain {
namespace {

/// Test points over the patch (in the foot frame), its bounding box shrunk by the tolerance.
std::vector<Eigen::Vector2d> patchSamples(const ConvexPolygon2& patch, const RegionEvalOptions& opt, double tolerance_m) {
  if (patch.empty()) fail(ErrorCategory::Input, "region evaluation: the contact patch is empty");
  if (!(opt.patch_spacing_m > 0)) fail(ErrorCategory::Input, "region evaluation: patch_spacing_m must be positive");
  Eigen::Vector2d lo = patch.vertices().front(), hi = lo;
  for (const auto& v : patch.vertices()) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  lo.array() += tolerance_m;
  hi.array() -= tolerance_m;
  std::vector<Eigen::Vector2d> pts;
  if ((hi.array() < lo.array()).any()) return {Eigen::Vector2d::Zero()};
  const int nx = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / opt.patch_spacing_m)));
  const int ny = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / opt.patch_spacing_m)));
  // the centre first: most unsupported placements fail there or at a corner
  pts.push_back(Eigen::Vector2d::Zero());
  for (const auto& corner : {lo, hi, Eigen::Vector2d(lo.x(), hi.y()), Eigen::Vector2d(hi.x(), lo.y())}) pts.push_back(corner);
  for (int i = 0; i <= nx; ++i)
    for (int j = 0; j <= ny; ++j) {
      const Eigen::Vector2d p(lo.x() + (hi.x() - lo.x()) * i / nx, lo.y() + (hi.y() - lo.y()) * j / ny);
      if (patch.contains(p, 1e-12)) pts.push_back(p);
    }
  return pts;
}

/// The face under (x, y) where it is steppable and agrees with `reference` (when set).
std::optional<GroundTruthSurface> consistentFace(const GroundTruthQuery& truth, double x, double y, const std::optional<Plane>& reference,
                                                 const RegionEvalOptions& opt, bool allow_floor) {
  const auto surface = truth(x, y);
  if (!surface) return std::nullopt;
  if (surface->is_floor && !allow_floor) return std::nullopt;
  if (std::abs(surface->plane.normal.z()) < std::cos(degToRad(opt.max_slope_deg))) return std::nullopt;
  if (!reference) return surface;
  if (std::abs(surface->plane.normal.dot(reference->normal)) < std::cos(degToRad(opt.normal_tolerance_deg))) return std::nullopt;
  const auto zt = surface->plane.heightAt(x, y);
  const auto zr = reference->heightAt(x, y);
  if (!zt || !zr || std::abs(*zt - *zr) > opt.height_tolerance_m) return std::nullopt;
  return surface;
}

/// As consistentFace, but a point in a crack narrower than gap_tolerance_m (in any direction,
/// tested along x, y and both diagonals) takes the support of the faces on both sides of it: a
/// heightmap cannot show a gap narrower than its cells (the acceptance's one-cell tolerance).
std::optional<GroundTruthSurface> supportAt(const GroundTruthQuery& truth, double x, double y, const std::optional<Plane>& reference,
                                            const RegionEvalOptions& opt, bool allow_floor) {
  auto face = consistentFace(truth, x, y, reference, opt, allow_floor);
  if (face || !(opt.gap_tolerance_m > 0)) return face;
  const double t = opt.gap_tolerance_m, d = t * std::sqrt(0.5);
  const std::array<Eigen::Vector2d, 4> dirs = {Eigen::Vector2d(t, 0), Eigen::Vector2d(0, t), Eigen::Vector2d(d, d), Eigen::Vector2d(d, -d)};
  for (const auto& u : dirs) {
    auto a = consistentFace(truth, x + u.x(), y + u.y(), reference, opt, allow_floor);
    if (!a) continue;
    // Both sides must agree with the reference, or (without one) with each other.
    const std::optional<Plane> ref = reference ? reference : std::optional<Plane>(a->plane);
    if (consistentFace(truth, x - u.x(), y - u.y(), ref, opt, allow_floor)) return a;
  }
  return std::nullopt;
}

bool supportedAt(const GroundTruthQuery& truth, const std::vector<Eigen::Vector2d>& samples, double x, double y, double yaw,
                 const Plane* region_plane, const RegionEvalOptions& opt, bool allow_floor = true) {
  // Supported = every test point of the patch rests on a true face that is not too steep and
  // agrees with the reference plane (the region's, or the face under the patch centre) within
  // the controller's tolerances. Coplanar neighbouring faces (blocks laid edge to edge) support
  // a foot together; a crack wider than the gap tolerance, a step or a tilt change under the
  // patch does not.
  const double c = std::cos(yaw), s = std::sin(yaw);
  std::optional<Plane> reference;
  if (region_plane) reference = *region_plane;
  for (const auto& p : samples) {
    const double qx = x + c * p.x() - s * p.y(), qy = y + s * p.x() + c * p.y();
    const auto surface = supportAt(truth, qx, qy, reference, opt, allow_floor);
    if (!surface) return false;
    if (!reference) reference = surface->plane;
  }
  return reference.has_value();
}

std::vector<double> yawSamples(double lo, double hi, int n) {
  if (hi - lo < 1e-12 || n < 2) return {0.5 * (lo + hi)};
  std::vector<double> t(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) t[static_cast<std::size_t>(k)] = lo + (hi - lo) * k / (n - 1);
  return t;
}

}  // namespace

bool footSupported(const GroundTruthQuery& truth, const ConvexPolygon2& patch, double x, double y, double yaw,
                   const Plane* region_plane, const RegionEvalOptions& options) {
  return supportedAt(truth, patchSamples(patch, options, options.edge_tolerance_m), x, y, yaw, region_plane, options);
}

GroundTruthQuery rasterTruth(std::shared_ptr<const Heightmap> truth, double floor_height_m, double floor_tolerance_m) {
  if (!truth) fail(ErrorCategory::Input, "region evaluation: no ground-truth raster");
  const bool has_normals = truth->normal_x.size() != 0 && truth->normal_y.size() != 0 && truth->normal_z.size() != 0;
  const double cos_level = std::cos(degToRad(5.0));
  return [truth, has_normals, floor_height_m, floor_tolerance_m, cos_level](double x, double y) -> std::optional<GroundTruthSurface> {
    const auto cell = truth->geometry.cellAt(x, y);
    if (!cell) return std::nullopt;
    const int r = cell->x(), c = cell->y();
    const float z = truth->height(r, c);
    if (!std::isfinite(z)) return std::nullopt;
    Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
    if (has_normals) {
      const Eigen::Vector3d m(truth->normal_x(r, c), truth->normal_y(r, c), truth->normal_z(r, c));
      if (m.allFinite() && m.norm() > 0.5) n = m.normalized();
    }
    const Eigen::Vector2d centre = truth->geometry.cellCenter(r, c);
    GroundTruthSurface s;
    s.surface_id = r * truth->geometry.cols + c;
    s.plane = Plane::fromPointNormal(Eigen::Vector3d(centre.x(), centre.y(), z), n).orientedUp();
    s.is_floor = std::abs(z - floor_height_m) <= floor_tolerance_m && std::abs(s.plane.normal.z()) >= cos_level;
    return s;
  };
}

RegionSetEval evaluateRegions(const RegionSet& regions, const GroundTruthQuery& truth, const ConvexPolygon2& patch,
                              const RegionEvalOptions& opt) {
  if (!truth) fail(ErrorCategory::Input, "region evaluation needs a ground-truth query");
  if (!(opt.sample_spacing_m > 0) || !(opt.coverage_spacing_m > 0))
    fail(ErrorCategory::Input, "region evaluation: sample spacings must be positive");
  regions.validate();
  const std::vector<Eigen::Vector2d> samples = patchSamples(patch, opt, opt.edge_tolerance_m);
  // Coverage counts what is truly steppable, so its patch is not shrunk by the tolerance.
  const std::vector<Eigen::Vector2d> full_patch = patchSamples(patch, opt, 0.0);
  RegionSetEval out;
  const double h = opt.sample_spacing_m, cell = h * h;
  for (const SafeRegion& region : regions.regions) {
    RegionEval ev;
    ev.region_id = region.id;
    const FootHalfspaces fh{region.A, region.b};
    const std::vector<double> yaws = yawSamples(region.yaw_min_rad, region.yaw_max_rad, opt.yaw_samples);
    // Bounding box of the allowed centres over the sampled yaws.
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
    for (double t : yaws) {
      const ConvexPolygon2 centres = footCentreSet(fh, t);
      for (const auto& v : centres.vertices()) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
    }
    if ((hi.array() >= lo.array()).all()) {
      // lattice aligned to the spacing so neighbouring regions are sampled alike
      for (double x = std::floor(lo.x() / h) * h + 0.5 * h; x <= hi.x(); x += h)
        for (double y = std::floor(lo.y() / h) * h + 0.5 * h; y <= hi.y(); y += h) {
          bool allowed = false, unsupported = false;
          for (double t : yaws) {
            if (!region.containsFoot(x, y, t)) continue;
            allowed = true;
            if (!supportedAt(truth, samples, x, y, t, &region.plane, opt)) {
              unsupported = true;
              break;
            }
          }
          if (allowed) ev.foot_centre_area_m2 += cell;
          if (unsupported) ev.unsupported_area_m2 += cell;
        }
    }
    if (!region.polygon.empty()) {
      // Plane error where a foot may stand: the region's plane against the true face under its
      // foot centres (the vertices and centroid of the centre set at the interval's middle yaw;
      // the controller takes the foot's height and tilt from the plane there). A region may span
      // coplanar faces, so each point takes its own face (in a crack narrower than the gap
      // tolerance, the face beside it that agrees with the region).
      const ConvexPolygon2 centres = footCentreSet(fh, 0.5 * (region.yaw_min_rad + region.yaw_max_rad));
      const ConvexPolygon2& at = centres.empty() ? region.polygon : centres;
      std::vector<Eigen::Vector2d> pts = {at.centroid()};
      for (const auto& v : at.vertices()) pts.push_back(v);
      for (std::size_t i = 0; i < pts.size(); ++i) {
        const Eigen::Vector2d& p = pts[i];
        auto face = supportAt(truth, p.x(), p.y(), std::optional<Plane>(region.plane), opt, true);
        if (!face) face = truth(p.x(), p.y());
        if (!face) {
          if (i == 0) {  // nothing under the centre: the region is not on the course
            ev.normal_error_deg = 90.0;
            ev.height_error_m = std::numeric_limits<double>::infinity();
            break;
          }
          continue;  // a centre over a gap: the unsupported area above counts it
        }
        if (i == 0) ev.on_ground_truth = true;
        ev.normal_error_deg =
            std::max(ev.normal_error_deg, radToDeg(std::acos(std::clamp(std::abs(face->plane.normal.dot(region.plane.normal)), 0.0, 1.0))));
        const auto zt = face->plane.heightAt(p.x(), p.y());
        const auto zr = region.plane.heightAt(p.x(), p.y());
        if (zt && zr) ev.height_error_m = std::max(ev.height_error_m, std::abs(*zt - *zr));
      }
    }
    out.foot_centre_area_m2 += ev.foot_centre_area_m2;
    out.unsupported_area_m2 += ev.unsupported_area_m2;
    out.max_normal_error_deg = std::max(out.max_normal_error_deg, ev.normal_error_deg);
    out.max_height_error_m = std::max(out.max_height_error_m, ev.height_error_m);
    out.regions.push_back(ev);
  }
  out.unsupported_fraction = out.foot_centre_area_m2 > 0 ? out.unsupported_area_m2 / out.foot_centre_area_m2 : 0.0;

  const Eigen::Vector4d& box = opt.coverage_box;
  if (box(1) > box(0) && box(3) > box(2)) {
    const double g = opt.coverage_spacing_m;
    const std::vector<double> yaws = yawSamples(opt.heading_rad - opt.yaw_half_range_rad, opt.heading_rad + opt.yaw_half_range_rad, opt.yaw_samples);
    // What is truly steppable takes no tolerance (as the full patch above): a crack counts, and
    // neighbouring faces make one top only within the coverage tolerances.
    RegionEvalOptions strict = opt;
    strict.gap_tolerance_m = 0.0;
    strict.height_tolerance_m = opt.coverage_height_tolerance_m;
    strict.normal_tolerance_deg = opt.coverage_normal_tolerance_deg;
    for (double x = box(0) + 0.5 * g; x < box(1); x += g)
      for (double y = box(2) + 0.5 * g; y < box(3); y += g) {
        bool steppable = true;
        for (double t : yaws)
          if (!supportedAt(truth, full_patch, x, y, t, nullptr, strict, opt.coverage_includes_floor)) {
            steppable = false;
            break;
          }
        if (!steppable) continue;
        out.steppable_area_m2 += g * g;
        for (const SafeRegion& region : regions.regions) {
          bool all = true;
          for (double t : yaws) all = all && region.containsFoot(x, y, t);
          if (all) {
            out.covered_area_m2 += g * g;
            break;
          }
        }
      }
    out.coverage = out.steppable_area_m2 > 0 ? out.covered_area_m2 / out.steppable_area_m2 : 1.0;
  } else {
    out.coverage = std::numeric_limits<double>::quiet_NaN();
  }
  return out;
}

}  // namespace footfall::terrain
