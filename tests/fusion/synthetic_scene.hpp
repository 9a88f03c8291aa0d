#pragma once
// Analytic depth rendering of simple terrain (a ground plane plus axis-aligned boxes) for exact
// TSDF / heightmap checks.

#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Geometry>

#include "footfall/core/camera.hpp"
#include "footfall/fusion/frame.hpp"

namespace footfall::test {

struct Box {
  Eigen::Vector3d lo, hi;
};

struct SyntheticScene {
  double ground_z = 0.0;
  bool has_ground = true;
  std::vector<Box> boxes;

  /// Distance along the unit ray (o, d) to the first surface; +inf if none.
  double intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    double best = std::numeric_limits<double>::infinity();
    if (has_ground && d.z() < -1e-9) {
      const double t = (ground_z - o.z()) / d.z();
      if (t > 0) best = t;
    }
    for (const Box& b : boxes) {
      double t0 = 0, t1 = best;
      bool hit = true;
      for (int a = 0; a < 3 && hit; ++a) {
        if (std::abs(d[a]) < 1e-12) {
          hit = o[a] >= b.lo[a] && o[a] <= b.hi[a];
          continue;
        }
        double ta = (b.lo[a] - o[a]) / d[a], tb = (b.hi[a] - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        hit = t0 <= t1;
      }
      if (hit && t0 > 0 && t0 < best) best = t0;
    }
    return best;
  }

  /// Height of the top surface at (x, y).
  double heightAt(double x, double y) const {
    double h = has_ground ? ground_z : -std::numeric_limits<double>::infinity();
    for (const Box& b : boxes)
      if (x >= b.lo.x() && x <= b.hi.x() && y >= b.lo.y() && y <= b.hi.y()) h = std::max(h, b.hi.z());
    return h;
  }
};

/// z-depth image (NaN where nothing is hit or beyond max_depth).
inline std::vector<float> renderDepth(const SyntheticScene& scene, const PinholeCamera& cam,
                                      const Eigen::Isometry3d& T_world_camera, double max_depth = 8.0) {
  std::vector<float> depth(std::size_t(cam.width) * cam.height, std::numeric_limits<float>::quiet_NaN());
  const Eigen::Vector3d o = T_world_camera.translation();
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d r = cam.ray(u, v);
      const double len = r.norm();
      const double t = scene.intersect(o, T_world_camera.linear() * r / len);
      const double z = t / len;
      if (std::isfinite(t) && z < max_depth) depth[std::size_t(v) * cam.width + u] = static_cast<float>(z);
    }
  return depth;
}

/// Texture of the scene surfaces (smooth blobs, so that image gradients exist everywhere).
inline float textureAt(const Eigen::Vector3d& p) {
  return static_cast<float>(0.5 + 0.2 * std::sin(9.0 * p.x() + 1.0) * std::cos(7.0 * p.y()) + 0.15 * std::sin(13.0 * p.y() + 5.0 * p.z()) +
                            0.1 * std::cos(17.0 * (p.x() + p.y())));
}

/// Intensity image of the textured scene (0 where nothing is hit).
inline std::vector<float> renderIntensity(const SyntheticScene& scene, const PinholeCamera& cam,
                                          const Eigen::Isometry3d& T_world_camera) {
  std::vector<float> img(std::size_t(cam.width) * cam.height, 0.0f);
  const Eigen::Vector3d o = T_world_camera.translation();
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d d = (T_world_camera.linear() * cam.ray(u, v)).normalized();
      const double t = scene.intersect(o, d);
      if (std::isfinite(t)) img[std::size_t(v) * cam.width + u] = textureAt(o + t * d);
    }
  return img;
}

inline fusion::FusionFrame makeFrame(const PinholeCamera& cam, const std::vector<float>& depth, double sigma = 0.005) {
  fusion::FusionFrame f;
  f.camera = cam;
  f.depth_m = {depth.data(), cam.width, cam.height, 0};
  f.default_sigma_m = sigma;
  return f;
}

/// Camera at `position` looking along world `forward` (tilted `pitch_down_rad` below the
/// horizon), image x to the right: OpenCV camera axes in a z-up world.
inline Eigen::Isometry3d lookingDown(const Eigen::Vector3d& position, double yaw_rad, double pitch_down_rad) {
  const Eigen::Vector3d fwd(std::cos(yaw_rad) * std::cos(pitch_down_rad), std::sin(yaw_rad) * std::cos(pitch_down_rad),
                            -std::sin(pitch_down_rad));
  const Eigen::Vector3d right = fwd.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down = fwd.cross(right);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = right;
  T.linear().col(1) = down;
  T.linear().col(2) = fwd;
  T.translation() = position;
  return T;
}

}  // namespace footfall::test
