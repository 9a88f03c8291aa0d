#include "footfall/terrain/config.hpp"

#include "footfall/core/error.hpp"

namespace footfall::terrain {

void TerrainConfig::visitFields(ConfigVisitor& v) {
  v.field("normal_radius_m", normal_radius_m, "radius of the local plane fit for normals");
  v.field("max_slope_deg", max_slope_deg, "steepest steppable surface");
  v.field("max_fit_residual_m", max_fit_residual_m, "local plane fit RMS above this is not planar");
  v.field("remove_ground", remove_ground, "remove the dominant floor plane");
  v.field("min_observations", min_observations, "cells with fewer observations are not steppable");
  v.field("max_height_variance_m2", max_height_variance_m2, "cells with larger height variance are not steppable");
  v.field("min_region_area_m2", min_region_area_m2, "drop regions smaller than this");
}

void TerrainConfig::validate() const {
  if (!(normal_radius_m > 0)) fail(ErrorCategory::Config, "terrain.normal_radius_m must be positive, got {}", normal_radius_m);
  if (!(max_slope_deg > 0 && max_slope_deg < 90))
    fail(ErrorCategory::Config, "terrain.max_slope_deg must be in (0, 90), got {}", max_slope_deg);
  if (!(max_fit_residual_m > 0)) fail(ErrorCategory::Config, "terrain.max_fit_residual_m must be positive");
  if (min_observations < 0) fail(ErrorCategory::Config, "terrain.min_observations must be >= 0");
  if (!(max_height_variance_m2 > 0)) fail(ErrorCategory::Config, "terrain.max_height_variance_m2 must be positive");
  if (!(min_region_area_m2 >= 0)) fail(ErrorCategory::Config, "terrain.min_region_area_m2 must be >= 0");
}

}  // namespace footfall::terrain
