#pragma once

#include "footfall/core/config.hpp"

namespace footfall::terrain {

/// Segmentation of the heightmap into safe convex regions (paper Sect. II-A, Algorithm 2).
struct TerrainConfig {
  double normal_radius_m = 0.05;       ///< neighbourhood of the local plane fit
  double max_slope_deg = 25.0;         ///< keeps the ~15 deg tilted cinder blocks steppable
  double max_fit_residual_m = 0.01;    ///< local plane fit RMS above this = not planar
  bool remove_ground = false;          ///< drop the floor plane (the paper did)
  int min_observations = 8;            ///< cells seen fewer times are not steppable
  double max_height_variance_m2 = 4e-4;///< (2 cm)^2
  double min_region_area_m2 = 0.02;    ///< smaller regions are dropped

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

}  // namespace footfall::terrain
