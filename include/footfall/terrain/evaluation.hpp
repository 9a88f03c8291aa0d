#pragma once
// Regions against ground truth (DESIGN.md §7): the foot placements a region allows that the true
// terrain does not fully support must be zero; the regions should cover the truly steppable
// foot-centre area; their planes should match the true surfaces.
//
// Ground truth is a point query, so any source can provide it (an analytic course, a labelled
// raster): at (x, y) the top surface there, its id (one id per planar face) and its plane.

#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "footfall/core/heightmap.hpp"
#include "footfall/core/plane.hpp"
#include "footfall/core/polygon.hpp"
#include "footfall/core/region.hpp"

namespace footfall::terrain {

struct GroundTruthSurface {
  int surface_id = -1;  ///< one id per planar face (informational)
  Plane plane;          ///< the face's plane, normal up
  bool is_floor = false;  ///< the floor (not counted in coverage unless asked)
};
/// Top surface at (x, y); nullopt where there is none (gap, outside the course).
using GroundTruthQuery = std::function<std::optional<GroundTruthSurface>(double x, double y)>;

struct RegionEvalOptions {
  double sample_spacing_m = 0.01;     ///< foot-centre grid inside each region
  int yaw_samples = 9;                ///< yaws over each region's interval (ends included)
  double patch_spacing_m = 0.01;      ///< support test points over the contact patch (edges always included)
  double edge_tolerance_m = 0.01;     ///< patch shrunk by this for the safety test (one grid cell; not for coverage)
  /// A test point in a crack narrower than this takes the support of the faces on both sides
  /// (one grid cell: a heightmap cannot show a narrower gap); 0 = every crack counts.
  double gap_tolerance_m = 0.0;
  double height_tolerance_m = 0.02;   ///< reference plane vs true surface under the patch (controller: 2-3 cm)
  double normal_tolerance_deg = 2.0;  ///< reference plane vs true face normals (controller: ~2 deg)
  double max_slope_deg = 25.0;        ///< a true face steeper than this does not support a foot
  /// Truly steppable area for coverage: foot centres on this grid inside [x_min, x_max] x [y_min, y_max]
  /// whose foot is supported for every sampled yaw of heading +- yaw_half_range.
  Eigen::Vector4d coverage_box = Eigen::Vector4d::Zero();  ///< x_min, x_max, y_min, y_max; zero = skip coverage
  double coverage_spacing_m = 0.01;
  /// For coverage, a foot is truly steppable on one block top: neighbouring faces count as one
  /// top only where they agree within the plane accuracy asked of a region (5 mm, 1 deg), not
  /// within the controller's tolerances above (a foot across a 2 cm step is safe, not a top).
  double coverage_height_tolerance_m = 0.005;
  double coverage_normal_tolerance_deg = 1.0;
  bool coverage_includes_floor = false;  ///< the paper removed the floor; so do the default regions
  double heading_rad = 0.0;
  double yaw_half_range_rad = 0.39269908169872414;  ///< pi/8
};

struct RegionEval {
  int region_id = 0;
  double foot_centre_area_m2 = 0.0;  ///< sampled area of centres allowed for some yaw
  double unsupported_area_m2 = 0.0;  ///< sampled area of centres with some allowed yaw unsupported
  double normal_error_deg = 0.0;     ///< max over the foot-centre set's vertices and centroid vs the true face under each
  double height_error_m = 0.0;       ///< the same points: region plane vs the true face under each
  bool on_ground_truth = false;      ///< a face exists under the centre set's centroid
};

struct RegionSetEval {
  std::vector<RegionEval> regions;
  double foot_centre_area_m2 = 0.0;
  double unsupported_area_m2 = 0.0;
  double unsupported_fraction = 0.0;    ///< of the allowed foot-centre area
  double steppable_area_m2 = 0.0;       ///< truly steppable foot-centre area (coverage box)
  double covered_area_m2 = 0.0;         ///< of it, allowed by some region for the whole heading interval
  double coverage = 0.0;                ///< covered / steppable (1 when nothing is steppable)
  double max_normal_error_deg = 0.0;
  double max_height_error_m = 0.0;
};

/// True if every test point of the contact patch at (x, y, yaw) lies on a true face not steeper
/// than max_slope_deg whose normal and height agree with `region_plane` (nullptr: with the face
/// under the patch centre) within normal_tolerance_deg and height_tolerance_m.
bool footSupported(const GroundTruthQuery& truth, const ConvexPolygon2& patch, double x, double y, double yaw,
                   const Plane* region_plane, const RegionEvalOptions& options);

/// Ground truth from a raster (e.g. a walk's `--save-maps` truth beside the map the planner
/// saw): at (x, y) the plane through the cell's height with the cell's normal layer (up where it
/// has none), one id per cell; cells within floor_tolerance_m of floor_height_m and within 5 deg
/// of level are floor. nullopt off the grid and on unknown cells.
GroundTruthQuery rasterTruth(std::shared_ptr<const Heightmap> truth, double floor_height_m, double floor_tolerance_m);

RegionSetEval evaluateRegions(const RegionSet& regions, const GroundTruthQuery& truth, const ConvexPolygon2& patch,
                              const RegionEvalOptions& options);

}  // namespace footfall::terrain
