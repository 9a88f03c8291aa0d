#pragma once
// Input of the fusion module: one depth frame with its per-pixel uncertainty. This is a
// non-owning view so that any producer (the stereo module's DepthFrame, an RGB-D reader, a
// renderer) can hand its buffers over without a copy; the application layer does the wiring.

#include <cstddef>
#include <optional>

#include <Eigen/Geometry>

#include "footfall/core/camera.hpp"

namespace footfall::fusion {

/// Row-major image view; stride in elements (0 means width).
template <class T>
struct ImageView {
  const T* data = nullptr;
  int width = 0;
  int height = 0;
  std::ptrdiff_t stride = 0;

  bool empty() const { return data == nullptr || width <= 0 || height <= 0; }
  std::ptrdiff_t rowStride() const { return stride > 0 ? stride : width; }
  const T& operator()(int u, int v) const { return data[v * rowStride() + u]; }
  const T* row(int v) const { return data + v * rowStride(); }
};

struct FusionFrame {
  PinholeCamera camera;
  ImageView<float> depth_m;      ///< z depth in metres; NaN, inf or <= 0 = invalid
  ImageView<float> sigma_m;      ///< optional per-pixel depth std; empty = default_sigma_m everywhere
  double default_sigma_m = 0.01;
  ImageView<float> intensity;    ///< optional grey image in [0, 1] (photometric tracking term)
  double timestamp_s = 0.0;
  /// The state estimator's camera pose (humanoid frame H:W), when there is one. Tracking uses
  /// its frame-to-frame motion as prior; heightmaps use it for Eq. 1.
  std::optional<Eigen::Isometry3d> T_world_camera_prior;

  /// Throws Error(Input) naming the problem: camera invalid, a view whose size differs from the
  /// camera, a non-positive default sigma.
  void validate() const;
  /// Pixels with a usable depth in [min_depth_m, max_depth_m].
  int validDepthCount(double min_depth_m, double max_depth_m) const;
};

/// Drops (sets NaN in depth and, when given, sigma) the pixels near a depth edge: a valid pixel
/// with a 4-neighbour that is invalid or whose disparity fB/z differs by more than `jump_px`
/// (fB = focal_baseline_px_m; in disparity a floor changes by a small, resolution-independent
/// amount per pixel, a step edge by much more). Stereo matching fattens the foreground across
/// occlusion edges: the wrong pixels are background pixels that took the foreground's disparity,
/// so they lie on the near (higher-disparity) side of the edge as matched. That side, and pixels
/// next to an invalid one, are dropped within `radius_px`; the far side only within
/// `background_radius_px` (negative: the same as radius_px). Without this the fattened band
/// lands as a ghost surface behind every step edge. With `span_px` > 1, pixels whose disparity
/// differs by more than `span_jump_px` from the pixel `span_px` away (in the same four
/// directions) are edges too: semi-global matching and the sub-pixel refinement also smear an
/// edge into a gradual ramp over a few pixels, each step below `jump_px`, which fuses as a slope
/// falling from a rim into its occlusion shadow. A plane's disparity changes by a constant
/// B n_y / h per pixel (~0.03 px for the floor seen from a head camera), far below such a ramp.
/// The span applies only while the mask is on (a radius above 0).
/// Returns the number of pixels dropped. Buffers are row-major with `stride` elements per row.
int maskDepthEdges(float* depth_m, float* sigma_m, int width, int height, std::ptrdiff_t stride, int radius_px, double jump_px,
                   double focal_baseline_px_m, int background_radius_px = -1, int span_px = 0, double span_jump_px = 1.0);

}  // namespace footfall::fusion
