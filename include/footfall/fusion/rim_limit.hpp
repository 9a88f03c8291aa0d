#pragma once

#include <vector>

#include "footfall/fusion/frame.hpp"

namespace footfall::fusion {

/// What `rimBehindLimits` needs of the volume's configuration for one frame (defaults: those of
/// FusionConfig at 1 cm voxels; TsdfVolume fills it from its configuration).
struct RimLimitParams {
  float min_depth_m = 0.3f;   ///< valid depth range
  float max_depth_m = 6.0f;
  float truncation_m = 0.04f;  ///< band = max(truncation, sigma_scale * sigma) at each pixel
  float sigma_scale = 3.0f;
  float default_sigma_m = 0.01f;  ///< for frames or pixels without a sigma
  float factor = 1.0f;            ///< fusion.rim_behind_factor
  int max_gap_px = 8;             ///< fusion.rim_jump_gap_px
  float min_limit_m = 0.01f;      ///< never below this (one voxel)
};

/// Per pixel of `frame`, how far behind its measured surface the truncation band may reach
/// (metres; +inf where unlimited), written to `limit_m` (row-major, width x height);
/// `rim_distance_px` gets each pixel's chamfer distance to the nearest rim pixel (capped at 64).
///
/// A rim pixel is the near side of a depth jump: its first valid neighbour in a row or column,
/// past at most `max_gap_px` invalid pixels, is farther by more than the pixel's band, and both
/// sides persist (the pixel behind it and the one beyond the far side continue their surfaces
/// within the band), so a single outlier pixel is no rim. Behind a surface's extension past
/// its rim lies the occlusion shadow, not the object. The image distance to the rim (+ 1/2 px
/// to the pixel edge) times depth / focal length is a lower bound of the surface's extent towards
/// it (foreshortening only lengthens it), and a ray behind the surface leaves the object past the
/// rim only after extent / cos(angle to the surface): a limit of factor x that with factor 1
/// keeps the band inside the object.
void rimBehindLimits(const FusionFrame& frame, const RimLimitParams& params, std::vector<float>& limit_m,
                     std::vector<float>& rim_distance_px);

}  // namespace footfall::fusion
