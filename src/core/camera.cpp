#include "footfall/core/camera.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "footfall/core/error.hpp"

namespace footfall {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
bool positive(double v) { return std::isfinite(v) && v > 0.0; }
}  // namespace

PinholeCamera PinholeCamera::fromFov(int width, int height, double hfov_rad, double vfov_rad) {
  if (!(hfov_rad > 0 && hfov_rad < 3.1) || !(vfov_rad > 0 && vfov_rad < 3.1))
    fail(ErrorCategory::Input, "camera field of view must be in (0, pi) radians, got {} x {}", hfov_rad, vfov_rad);
  PinholeCamera c;
  c.width = width;
  c.height = height;
  c.fx = 0.5 * width / std::tan(0.5 * hfov_rad);
  c.fy = 0.5 * height / std::tan(0.5 * vfov_rad);
  c.cx = 0.5 * (width - 1);
  c.cy = 0.5 * (height - 1);
  c.validate();
  return c;
}

PinholeCamera PinholeCamera::fromK(const Eigen::Matrix3d& K, int width, int height) {
  PinholeCamera c;
  c.width = width;
  c.height = height;
  c.fx = K(0, 0);
  c.fy = K(1, 1);
  c.cx = K(0, 2);
  c.cy = K(1, 2);
  c.validate();
  return c;
}

Eigen::Matrix3d PinholeCamera::K() const {
  Eigen::Matrix3d K;
  K << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return K;
}

void PinholeCamera::validate() const {
  if (width <= 0 || height <= 0) fail(ErrorCategory::Input, "camera size must be positive, got {}x{}", width, height);
  if (!positive(fx)) fail(ErrorCategory::Input, "camera fx must be positive and finite, got {}", fx);
  if (!positive(fy)) fail(ErrorCategory::Input, "camera fy must be positive and finite, got {}", fy);
  if (!std::isfinite(cx) || !std::isfinite(cy)) fail(ErrorCategory::Input, "camera principal point must be finite");
}

std::optional<Eigen::Vector2d> PinholeCamera::project(const Eigen::Vector3d& p) const {
  if (!(p.z() > 0.0)) return std::nullopt;
  return Eigen::Vector2d(fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy);
}

Eigen::Vector3d PinholeCamera::unproject(double u, double v, double depth_m) const {
  return ray(u, v) * depth_m;
}

Eigen::Vector3d PinholeCamera::ray(double u, double v) const { return {(u - cx) / fx, (v - cy) / fy, 1.0}; }

bool PinholeCamera::inImage(const Eigen::Vector2d& uv, double margin_px) const {
  return uv.x() >= -0.5 + margin_px && uv.y() >= -0.5 + margin_px && uv.x() < width - 0.5 - margin_px &&
         uv.y() < height - 0.5 - margin_px;
}

PinholeCamera PinholeCamera::scaled(double scale) const {
  if (!positive(scale)) fail(ErrorCategory::Input, "camera scale must be positive, got {}", scale);
  PinholeCamera c;
  c.width = std::max(1, static_cast<int>(std::lround(width * scale)));
  c.height = std::max(1, static_cast<int>(std::lround(height * scale)));
  // Pixel centres at integer coordinates: u' + 0.5 = s (u + 0.5).
  c.fx = fx * scale;
  c.fy = fy * scale;
  c.cx = (cx + 0.5) * scale - 0.5;
  c.cy = (cy + 0.5) * scale - 0.5;
  return c;
}

void StereoRig::validate() const {
  left.validate();
  if (!positive(baseline_m)) fail(ErrorCategory::Input, "stereo baseline must be positive, got {} m", baseline_m);
}

double StereoRig::depthFromDisparity(double d) const { return d > 0.0 ? left.fx * baseline_m / d : kNaN; }

double StereoRig::disparityFromDepth(double z) const { return z > 0.0 ? left.fx * baseline_m / z : kNaN; }

double StereoRig::depthSigma(double z, double sigma_d) const { return z * z * sigma_d / (left.fx * baseline_m); }

}  // namespace footfall
