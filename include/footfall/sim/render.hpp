#pragma once
// Embree stereo renderer: a rectified pair from the course plus dynamic objects, with
// procedural textures, Lambertian sun + ambient shading with shadows, anti-aliasing, optional
// motion blur, and a sensor model (exposure, photon and read noise, 8-bit clipping).
// Ground-truth depth and the robot self-mask come with every pair.

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "footfall/core/camera.hpp"
#include "footfall/sim/config.hpp"
#include "footfall/sim/texture.hpp"
#include "footfall/sim/world.hpp"

namespace footfall::sim {

struct StereoFrame {
  cv::Mat left, right;  ///< CV_8UC1 rectified images
  cv::Mat depth_gt;     ///< CV_32FC1, left camera, metres along the optical axis; NaN = nothing (sky)
  cv::Mat self_mask;    ///< CV_8UC1, 255 where the left camera sees the robot itself
  Eigen::Isometry3d T_world_left = Eigen::Isometry3d::Identity();
};

/// Camera velocity in the world frame during the exposure (for motion blur).
struct CameraMotion {
  Eigen::Vector3d linear_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_radps = Eigen::Vector3d::Zero();
};

/// OpenCV camera frame (x right, y down, z forward) of a head at `position` heading `yaw_rad`
/// and pitched down by `pitch_down_rad` (world x forward, y left, z up).
Eigen::Isometry3d cameraPoseLooking(const Eigen::Vector3d& position, double yaw_rad, double pitch_down_rad);

/// A camera (OpenCV frame) above and behind the course start, looking at the middle of the
/// course's boxes, that keeps the whole course in a view of `hfov_deg` x `vfov_deg`.
Eigen::Isometry3d overviewCameraPose(const Course& course, double hfov_deg, double vfov_deg);

/// A noise-free overview picture of the course (textures, sun and shadows as the stereo camera
/// sees them) from overviewCameraPose, `width_px` x `height_px` with a 70 deg horizontal view.
cv::Mat renderOverview(const World& world, SimConfig config, int width_px, int height_px);

class StereoRenderer {
 public:
  StereoRenderer(const World& world, const SimConfig& config);

  /// The rectified rig: both cameras share K, right = left + baseline along left x.
  const StereoRig& rig() const { return rig_; }

  /// Renders the pair seen from the left camera pose (OpenCV camera frame in the world).
  /// Deterministic for (config.seed, frame_index).
  StereoFrame render(const RayScene& scene, const Eigen::Isometry3d& T_world_left, int frame_index,
                     const CameraMotion& motion = {}) const;

  /// One camera's image (camera_id 0 = left, 1 = right, used to decorrelate noise).
  cv::Mat renderImage(const RayScene& scene, const Eigen::Isometry3d& T_world_camera, int frame_index, int camera_id,
                      const CameraMotion& motion = {}) const;
  /// Ground-truth depth (pixel-centre rays) and, if requested, the self-mask.
  cv::Mat renderDepth(const RayScene& scene, const Eigen::Isometry3d& T_world_camera, cv::Mat* self_mask = nullptr) const;

  /// Noise-free radiance of the surface a ray hits (for tests and for the sensor model).
  double radiance(const RayScene& scene, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;

 private:
  const World& world_;
  SimConfig config_;
  StereoRig rig_;
  Eigen::Vector3d sun_dir_;
  struct Shading {
    const TextureTile* tile = nullptr;
    float inv_scale = 1.0f;
    float grey = 0.5f;
    float amplitude = 0.0f;  ///< relative albedo modulation
  };
  std::vector<Shading> shading_;  ///< per world material
};

}  // namespace footfall::sim
