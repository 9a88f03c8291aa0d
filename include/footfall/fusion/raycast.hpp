#pragma once
// Raycasting the TSDF (Sect. III-B post-processing output and the tracking model): a virtual
// depth, vertex and normal image from any camera pose, with trilinear interpolation and the
// minimum-weight + minimum-observation gates, so dynamic objects never show up.

#include <vector>

#include <Eigen/Geometry>

#include "footfall/core/camera.hpp"
#include "footfall/fusion/tsdf_volume.hpp"

namespace footfall::fusion {

struct RaycastOptions {
  double min_depth_m = 0.3;
  double max_depth_m = 6.0;
  double min_weight = 1.0;
  int min_observations = 8;
  /// Step through voxels that fail the gates: half the truncation band, so that the + side of
  /// any gated surface (at least one band thick) is still sampled.
  double unknown_step_m = 0.02;
  /// March eight rays per AVX2 register where the CPU has it (the same images bit for bit).
  bool simd = true;

  static RaycastOptions fromConfig(const FusionConfig& config);
};

/// Row-major images of one raycast; vertex/normal in the world (tracking) frame. Invalid
/// pixels: depth NaN, vertex and normal NaN.
struct RaycastImages {
  PinholeCamera camera;
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  std::vector<float> depth_m;
  std::vector<Eigen::Vector3f> vertex_world;
  std::vector<Eigen::Vector3f> normal_world;

  /// Sizes the buffers for `camera` (no allocation when the size is unchanged).
  void resize(const PinholeCamera& camera);
  int validCount() const;
  bool valid(int u, int v) const { return depth_m[std::size_t(v) * camera.width + u] == depth_m[std::size_t(v) * camera.width + u]; }
};

/// Casts one ray per pixel of `camera` at `T_world_camera` into `volume` (parallel on the
/// volume's worker threads). Empty blocks are skipped whole; the step shrinks with the SDF; the
/// surface is the first + to - zero crossing, refined linearly between trilinear samples.
void raycast(const TsdfVolume& volume, const PinholeCamera& camera, const Eigen::Isometry3d& T_world_camera,
             const RaycastOptions& options, RaycastImages& out);

}  // namespace footfall::fusion
