#pragma once
// Camera models. Camera frame is OpenCV's: x right, y down, z forward (DESIGN.md §3).

#include <optional>

#include <Eigen/Core>

namespace footfall {

struct PinholeCamera {
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;

  /// Camera with the given horizontal and vertical field of view, principal point at the
  /// image centre (pixel centres at integer coordinates: cx = (width - 1) / 2).
  static PinholeCamera fromFov(int width, int height, double hfov_rad, double vfov_rad);
  static PinholeCamera fromK(const Eigen::Matrix3d& K, int width, int height);

  Eigen::Matrix3d K() const;
  /// Throws Error(Input) naming the bad field if sizes or focal lengths are not positive and finite.
  void validate() const;

  /// Pixel of a point in the camera frame; nullopt behind the camera (z <= 0).
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_camera) const;
  /// Point at depth z (along the optical axis, not along the ray) seen at pixel (u, v).
  Eigen::Vector3d unproject(double u, double v, double depth_m) const;
  /// Unit-free direction (x/z, y/z, 1) of the ray through (u, v).
  Eigen::Vector3d ray(double u, double v) const;
  bool inImage(const Eigen::Vector2d& uv, double margin_px = 0.0) const;

  /// Same camera at a different resolution (scale > 0, e.g. 0.5 for a pyramid level).
  PinholeCamera scaled(double scale) const;
};

/// A rectified stereo pair: both cameras share K and size; the right camera sits `baseline_m`
/// along the left camera's +x axis. Disparity d = fx * B / z.
struct StereoRig {
  PinholeCamera left;
  double baseline_m = 0.0;

  void validate() const;
  double depthFromDisparity(double disparity_px) const;  ///< NaN for d <= 0
  double disparityFromDepth(double depth_m) const;       ///< NaN for z <= 0
  /// First-order stereo depth error: sigma_z = z^2 * sigma_d / (fx * B).
  double depthSigma(double depth_m, double disparity_sigma_px) const;
  /// Right camera pose in the left camera frame (pure translation along +x).
  Eigen::Vector3d rightCameraOffset() const { return {baseline_m, 0.0, 0.0}; }
};

}  // namespace footfall
