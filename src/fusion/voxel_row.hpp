#pragma once
// Private to the fusion module: the per-voxel update of TsdfVolume::integrate for one block row
// of eight voxels, after their projection. The portable loop lives in tsdf_volume.cpp; this is
// its AVX2 twin, chosen at run time, which does the same float operations in the same order
// per lane, so both give the same volume bit for bit.
#include <cstdint>

#include <Eigen/Core>

#include "footfall/fusion/tsdf_volume.hpp"

namespace footfall::fusion::detail {

struct RowUpdateParams {
  const TsdfVolume::PixelBand* pixels;
  const float* depth;  ///< the records' depth_m alone, densely (fewer cache lines per gather)
  const float* sigma;  ///< per pixel: the depth sigma the records' band and weight came from
  int width, height;
  bool carve;
  bool rim_limit;  ///< whether the records' behind_limit_m is used (else +inf)
  float max_weight;
  float truncation, sigma_scale, reference_sigma2;  ///< band = max(truncation, sigma_scale sigma), weight = clamp(reference_sigma2 / sigma^2)
  // projection
  float fx, fy, cx, cy;
  float min_depth;  ///< voxels nearer than this (camera z) are skipped
  float u_hi, v_hi;  ///< width - 0.5, height - 0.5
};

/// Whether this CPU runs updateRowAvx2 (checked once).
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

}  // namespace footfall::fusion::detail
