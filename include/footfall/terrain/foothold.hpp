#pragma once
// Foothold refinement: the plane of the map under one planned contact patch.

#include <optional>

#include "footfall/core/heightmap.hpp"
#include "footfall/core/plane.hpp"
#include "footfall/core/robot.hpp"
#include "footfall/terrain/config.hpp"
#include "footfall/core/footstep.hpp"

namespace footfall::terrain {

struct FootholdFit {
  Plane plane;               ///< least-squares plane of the cells under the contact patch, oriented up
  double height_m = 0.0;     ///< of that plane at the foot centre
  double rms_residual_m = 0.0;
  double known_fraction = 0.0;
  int cells = 0;
};

/// The plane of the heightmap cells whose centres lie under the contact patch of `step` (the
/// foot's contact_length_m x contact_width_m at its yaw). nullopt where too few of them are known,
/// they are collinear, or the fit is rougher than `options.max_residual_m`.
///
/// A region's plane is fitted over its whole segment: on a fused map it averages the smear
/// along the segment's rims and, where two faces meet at a shallow crease, both faces. The foot
/// rests on the patch under it only, so the walking loop commands the foot's height and
/// orientation from this local fit when it agrees with the region (refineFoothold).
std::optional<FootholdFit> fitFoothold(const Heightmap& map, const Footstep& step, const FootConfig& foot,
                                       const FootholdFitOptions& options = {});

/// `step` with its height and normal from fitFoothold, when the fit exists and lies within
/// max_tilt_change_deg and max_height_change_m of the step as planned; otherwise `step`
/// unchanged. The position in x, y, the yaw and the region are never changed.
Footstep refineFoothold(const Heightmap& map, const Footstep& step, const FootConfig& foot,
                        const FootholdFitOptions& options = {});

}  // namespace footfall::terrain
