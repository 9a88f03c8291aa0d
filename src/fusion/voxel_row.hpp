#pragma once
// Private to the fusion module: the per-voxel update of TsdfVolume::integrate for one block row
// of eight voxels, after their projection. The portable loop lives in tsdf_volume.cpp; this is
// its AVX2 twin, chosen at run time, which does the same float operations in the same order
// per lane, so both give the same volume bit for bit.
#include <cstdint>

#include "footfall/fusion/tsdf_volume.hpp"

namespace footfall::fusion::detail {

/// The eight voxels of one block row, projected: camera coordinates, normalised image
/// coordinates, pixel coordinates and the nearest pixel's index (-1: behind the camera or off
/// the image).
struct ProjectedRow {
  alignas(32) float X[TsdfVolume::kBlock];
  alignas(32) float Y[TsdfVolume::kBlock];
  alignas(32) float Z[TsdfVolume::kBlock];
  alignas(32) float XN[TsdfVolume::kBlock];
  alignas(32) float YN[TsdfVolume::kBlock];
  alignas(32) float U[TsdfVolume::kBlock];
  alignas(32) float V[TsdfVolume::kBlock];
  alignas(32) int pixel[TsdfVolume::kBlock];
};

struct RowUpdateParams {
  const TsdfVolume::PixelBand* pixels;
  const float* depth;  ///< the records' depth_m alone, densely (fewer cache lines per gather)
  int width, height;
  bool carve;
  float max_weight;
  // projection
  float fx, fy, cx, cy;
  float min_depth;  ///< voxels nearer than this (camera z) are skipped
  float u_hi, v_hi;  ///< width - 0.5, height - 0.5
};

/// Whether this CPU runs updateRowAvx2 (checked once).
bool cpuHasAvx2();

/// Projects the eight voxels of `row` (camera coordinates in p.X, p.Y, p.Z; the other members of
/// `p` are not read) and updates them by TsdfVolume::integrate's rules; returns how many were
/// updated and adds the carved ones to `carved`. Only call when cpuHasAvx2().
int updateRowAvx2(const RowUpdateParams& params, const ProjectedRow& p, Voxel* row, std::int64_t& carved);

/// Smallest SDF of the block's voxels with weight (+inf: none), as TsdfVolume keeps it per block.
/// (Signed zeros may come out either way; the summary is only compared with 0.)
float blockMinSdfAvx2(const Voxel* block);

}  // namespace footfall::fusion::detail
