#include "footfall/fusion/config.hpp"

#include <cmath>

#include "footfall/core/error.hpp"

namespace footfall::fusion {

void FusionConfig::visitFields(ConfigVisitor& v) {
  v.field("voxel_size_m", voxel_size_m, "TSDF voxel edge length");
  v.field("volume_size_m", volume_size_m, "rolling window extent [x, y, z]");
  v.field("truncation_m", truncation_m, "minimum truncation band");
  v.field("truncation_sigma_scale", truncation_sigma_scale, "band widens to this many depth sigmas");
  v.field("max_weight", max_weight, "cap on the accumulated voxel weight");
  v.field("min_observations", min_observations, "dynamic filter: minimum frames a voxel must be seen in");
  v.field("heightmap_resolution_m", heightmap_resolution_m, "heightmap cell size");
}

void FusionConfig::validate() const {
  if (!(voxel_size_m > 0 && voxel_size_m < 1)) fail(ErrorCategory::Config, "fusion.voxel_size_m must be in (0, 1) m, got {}", voxel_size_m);
  if (volume_size_m.size() != 3) fail(ErrorCategory::Config, "fusion.volume_size_m must have 3 entries, got {}", volume_size_m.size());
  for (double s : volume_size_m)
    if (!(s >= voxel_size_m)) fail(ErrorCategory::Config, "fusion.volume_size_m entries must be >= voxel_size_m, got {}", s);
  if (!(truncation_m > voxel_size_m)) fail(ErrorCategory::Config, "fusion.truncation_m ({}) must exceed voxel_size_m ({})", truncation_m, voxel_size_m);
  if (!(truncation_sigma_scale >= 0)) fail(ErrorCategory::Config, "fusion.truncation_sigma_scale must be >= 0");
  if (!(max_weight > 0)) fail(ErrorCategory::Config, "fusion.max_weight must be positive");
  if (min_observations < 0) fail(ErrorCategory::Config, "fusion.min_observations must be >= 0");
  if (!(heightmap_resolution_m > 0)) fail(ErrorCategory::Config, "fusion.heightmap_resolution_m must be positive");
}

}  // namespace footfall::fusion
