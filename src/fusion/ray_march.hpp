#pragma once
// Private to the fusion module: the raycast's march (raycast.cpp) for eight rays at once on
// AVX2, chosen at run time. Each lane takes exactly the steps the scalar march takes for its ray,
// with the same float operations in the same order (no FMA), so both give the same images bit for
// bit. Built where the AVX2 voxel kernels are (FOOTFALL_FUSION_AVX2).
#include <cstdint>

#include <Eigen/Core>

#include "footfall/fusion/tsdf_volume.hpp"
#include "voxel_row.hpp"

namespace footfall::fusion::detail {

/// What the march reads of the volume, window-relative (positions in metres from the window's
/// min corner, voxel and block indices from its min corner).
struct MarchVolume {
  const Voxel* voxels;
  const std::uint8_t* super_state;  ///< TsdfVolume::superblockStateData() (padded)
  const float* block_min_sdf;       ///< per storage block
  int nvx, nvy, nvz;                ///< voxels per axis
  int blocks_x, blocks_y, blocks_z;
  int ring_x, ring_y, ring_z;       ///< TsdfVolume::ringOffset()
  int supers_x, supers_y;           ///< superblocks per axis
  float vs, inv_vs;
  float min_q;                      ///< minimum weight_q of a usable voxel
  int min_obs;
  float unknown_step;               ///< step through unusable voxels and outside the window
  float o_x, o_y, o_z;              ///< ray origin, window-relative
};

/// The march state of eight rays, one per lane (structure of arrays). A lane with live = 0 holds
/// no ray and is left alone.
struct MarchLanes {
  alignas(32) float t[8], t0[8], t1[8];
  alignas(32) float dx[8], dy[8], dz[8];
  alignas(32) float inv_dx[8], inv_dy[8], inv_dz[8];
  alignas(32) float prev_t[8], prev_sdf[8], no_skip_until[8];
  alignas(32) std::int32_t live[8], prev_valid[8], prev_tri[8], after_free[8];  ///< 0 or -1
  alignas(32) float hit_sdf[8];  ///< set for lanes that stopped at a + to - crossing
};

#if FOOTFALL_FUSION_AVX2
/// Steps every live lane until at least one finishes (or max_steps steps): a lane finishes when
/// its t passes t1 (no surface) or when it meets a + to - crossing between prev_t (SDF prev_sdf)
/// and t (SDF hit_sdf), the crossing's refinement left to the caller. Returns the finished lanes
/// as a bit mask and their crossings in `crossings`. Only call when cpuHasAvx2().
unsigned marchLanesAvx2(const MarchVolume& volume, MarchLanes& lanes, int max_steps, unsigned& crossings);

/// The raycast's normal gradient (central differences of the trilinear SDF, MarchGrid::gradient)
/// at the window-relative points of the lanes set in `lanes` (arrays of eight). Returns the lanes
/// whose neighbourhood is inside the window and passes the gates; their gradients are written.
unsigned gradientsAvx2(const MarchVolume& volume, const float* px, const float* py, const float* pz, unsigned lanes, float* grad_x,
                       float* grad_y, float* grad_z);
#endif

}  // namespace footfall::fusion::detail
