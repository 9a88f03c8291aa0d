#pragma once
// Fusion benchmark scene and the footfall side of `footfall bench fusion` (the Open3D
// VoxelBlockGrid side lives in bench/fusion_open3d.cpp so that Open3D stays out of the
// library). The scene is terrain the paper's robot looks at: a floor with blocks, seen from
// 1.2 m with the camera pitched 50 deg down while it walks forward, rendered analytically with
// stereo-like depth noise, so both fusion pipelines get identical frames and an exact height
// ground truth.

#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "footfall/core/camera.hpp"
#include "footfall/core/heightmap.hpp"
#include "footfall/core/json.hpp"

namespace footfall::fusion {

struct FusionBenchOptions {
  int frames = 30;
  int width = 512, height = 512;  ///< input depth frames (the tracking model raycast is half of it)
  double voxel_size_m = 0.01;
  double truncation_m = 0.04;
  int threads = 2;
  double noise_sigma_at_1m = 0.002;  ///< depth noise sigma = this * z^2 (stereo-like)
};

struct FusionBenchScene {
  struct Box {
    Eigen::Vector3d lo, hi;
  };
  PinholeCamera camera;
  std::vector<Box> boxes;  ///< on a floor at z = 0
  std::vector<Eigen::Isometry3d> T_world_camera;
  std::vector<std::vector<float>> depth_m, sigma_m;  ///< row-major, NaN invalid
  /// Evaluation cells: floor and block tops more than 2 cm from any edge.
  GridGeometry eval_grid;

  double heightAt(double x, double y) const;
  /// Whether (x, y) is more than `margin_m` from every block edge.
  bool awayFromEdges(double x, double y, double margin_m) const;
};

FusionBenchScene fusionBenchScene(const FusionBenchOptions& options);

struct HeightErrorStats {
  double rmse_m = 0, mean_m = 0, p95_abs_m = 0, coverage = 0;  ///< over eval cells away from edges
  int cells = 0;
};
/// Height error of `height_at(x, y)` (nullopt = unknown) on the scene's evaluation cells.
template <class F>
HeightErrorStats heightErrors(const FusionBenchScene& scene, F&& height_at);

struct FusionBenchResult {
  std::vector<double> integrate_ms, heightmap_ms, raycast_ms, track_ms, frame_ms;
  HeightErrorStats height;
  double volume_memory_mb = 0;
  bool simd = false;  ///< whether integration ran the AVX2 kernel
  int raycast_width = 0, raycast_height = 0;
};

/// Runs the footfall pipeline (tracking fused with the exact poses as prior, integration,
/// tracking-model raycast, heightmap every frame) and measures per-stage times.
FusionBenchResult benchFootfallFusion(const FusionBenchScene& scene, const FusionBenchOptions& options);

/// Peak resident set size of this process in MB (VmHWM), 0 if unknown.
double peakMemoryMb();
/// The machine's load average over 1, 5 and 15 min (/proc/loadavg); empty if unknown. Timings
/// on a shared machine are comparable only at similar load, so the JSON reports it.
std::vector<double> loadAverage();

Json fusionBenchJson(const FusionBenchOptions& options, const FusionBenchResult& ours);

// --- implementation of the template -------------------------------------------------------
HeightErrorStats summariseHeightErrors(std::vector<double> errors, int cells);

template <class F>
HeightErrorStats heightErrors(const FusionBenchScene& scene, F&& height_at) {
  std::vector<double> errors;
  int cells = 0;
  const GridGeometry& g = scene.eval_grid;
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const Eigen::Vector2d p = g.cellCenter(r, c);
      if (!scene.awayFromEdges(p.x(), p.y(), 0.02)) continue;
      ++cells;
      const std::optional<double> h = height_at(p.x(), p.y());
      if (h) errors.push_back(*h - scene.heightAt(p.x(), p.y()));
    }
  return summariseHeightErrors(std::move(errors), cells);
}

}  // namespace footfall::fusion
