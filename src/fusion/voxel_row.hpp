#pragma once
// Private to the fusion module: the per-voxel update of TsdfVolume::integrate for block rows of
// eight voxels. The portable loop lives in tsdf_volume.cpp; this is its AVX2 twin, chosen at run
// time, which does the same float operations in the same order per lane, so both give the same
// volume bit for bit. Built on x86 only (FOOTFALL_FUSION_AVX2; -DFOOTFALL_NO_AVX2 leaves it out);
// elsewhere the portable loop runs.
#include <cstdint>

#include <Eigen/Core>

#include "footfall/fusion/tsdf_volume.hpp"

#if (defined(__x86_64__) || defined(__i386__)) && !defined(FOOTFALL_NO_AVX2)
#define FOOTFALL_FUSION_AVX2 1
#else
#define FOOTFALL_FUSION_AVX2 0
#endif

namespace footfall::fusion::detail {

struct RowUpdateParams {
  const float* depth;  ///< per pixel: depth (NaN where invalid), as in the frame's pixel table
  const float* sigma;  ///< per pixel: the depth sigma the table's band and weight came from
  const float* behind_limit;  ///< per pixel: the rim band limit; nullptr when off (+inf)
  int width, height;
  bool carve;
  float max_weight;
  float truncation, sigma_scale, reference_sigma2;  ///< band = max(truncation, sigma_scale sigma), weight = clamp(reference_sigma2 / sigma^2)
  // projection
  float fx, fy, cx, cy;
  float min_depth;  ///< voxels nearer than this (camera z) are skipped
  float u_hi, v_hi;  ///< width - 0.5, height - 0.5
};

#if FOOTFALL_FUSION_AVX2
/// Whether this CPU runs the kernels below (checked once).
bool cpuHasAvx2();

/// Projects the eight voxels of each of two rows (camera coordinates start + k * step, summed one
/// step at a time as the portable loop does) and updates them by TsdfVolume::integrate's rules;
/// returns how many were updated and adds the carved ones to `carved`. Only call when
/// cpuHasAvx2().
int updateRowPairAvx2(const RowUpdateParams& params, const Eigen::Vector3f& start0, const Eigen::Vector3f& start1,
                      const Eigen::Vector3f& step, Voxel* row0, Voxel* row1, std::int64_t& carved);

/// Smallest SDF of the block's voxels with weight (+inf: none), as TsdfVolume keeps it per block.
/// (Signed zeros may come out either way; the summary is only compared with 0.)
float blockMinSdfAvx2(const Voxel* block);
#else
inline bool cpuHasAvx2() { return false; }
#endif

}  // namespace footfall::fusion::detail
