#pragma once

#include <vector>

#include "footfall/core/config.hpp"

namespace footfall::fusion {

/// Rolling TSDF fusion and camera tracking (paper Sect. III).
struct FusionConfig {
  double voxel_size_m = 0.01;
  std::vector<double> volume_size_m = {4.0, 4.0, 2.0};  ///< x, y, z extent of the rolling window
  double truncation_m = 0.04;          ///< base truncation band; widened by the depth sigma
  double truncation_sigma_scale = 3.0; ///< band = max(truncation_m, scale * sigma_z)
  double max_weight = 64.0;            ///< weight cap so the map can still forget
  int min_observations = 8;            ///< voxels seen fewer times are excluded from outputs
  double heightmap_resolution_m = 0.01;

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

}  // namespace footfall::fusion
