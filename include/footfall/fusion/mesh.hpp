#pragma once
// Surface mesh of the TSDF zero level set (marching tetrahedra: each voxel cube is split into six
// tetrahedra, which needs no case tables and gives a watertight surface), gated like raycasting.

#include <vector>

#include <Eigen/Core>

#include "footfall/fusion/tsdf_volume.hpp"

namespace footfall::fusion {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;  ///< world (tracking) frame
  std::vector<Eigen::Vector3i> triangles; ///< indices into vertices, counter-clockwise seen from free space
};

/// Zero crossing of the SDF between usable voxels (weight >= min_weight, observations >= min_observations).
TriangleMesh extractMesh(const TsdfVolume& volume, double min_weight, int min_observations);

}  // namespace footfall::fusion
