#pragma once
// One fusion step per frame (Sect. III): predict the camera from the state estimator's motion,
// track it against the model, move the rolling window, integrate, and raycast the model for
// the next frame. The map lives in the tracking frame C:W; heightmaps are delivered in the
// humanoid frame H:W through Eq. 1.
//
// Threads: process() runs on one thread (the perception thread) while heightmap(),
// heightmapFootprint(), humanoidFromTrackingFrame() and hasMap() may be called from others: the
// volume is written only under the pipeline's lock, which those readers take too. Tracking and
// the model raycast run outside it, so a reader waits at most for one integration.

#include <functional>
#include <mutex>
#include <optional>
#include <string>

#include <Eigen/Geometry>

#include "footfall/core/heightmap.hpp"
#include "footfall/core/profiler.hpp"
#include "footfall/fusion/heightmap_extraction.hpp"
#include "footfall/fusion/raycast.hpp"
#include "footfall/fusion/tracker.hpp"
#include "footfall/fusion/tsdf_volume.hpp"

namespace footfall::fusion {

struct FrameResult {
  TrackingResult tracking;
  IntegrationStats integration;
  bool integrated = false;
  std::string skip_reason;  ///< why the frame was not integrated (empty when it was)
};

class FusionPipeline {
 public:
  explicit FusionPipeline(const FusionConfig& config);

  /// Pose of the first frame in C:W; default: the first frame's prior, else identity.
  void setInitialPose(const Eigen::Isometry3d& T_world_camera);

  /// Where the rolling window is centred for a camera pose in C:W (default: window_ahead_m
  /// along the optical axis, window_height_offset_m vertically).
  using WindowTarget = std::function<Eigen::Vector3d(const Eigen::Isometry3d& T_world_camera)>;
  void setWindowTarget(WindowTarget target) { window_target_ = std::move(target); }

  /// Processes one frame. Frames without usable depth, or whose prior jumps implausibly, are
  /// skipped (reason in the result, logged) and leave the map untouched.
  FrameResult process(const FusionFrame& frame);

  /// The volume itself, for single-threaded use (not guarded).
  const TsdfVolume& volume() const { return volume_; }
  const FusionConfig& config() const { return config_; }
  int framesProcessed() const { return frames_; }
  /// True once a frame has been integrated (thread-safe).
  bool hasMap() const;
  /// Camera pose of the last processed frame in C:W (the processing thread's view).
  const Eigen::Isometry3d& cameraPose() const { return T_world_camera_; }
  /// Eq. 1 from the last frame that had a prior; nullopt if none had.
  std::optional<Eigen::Isometry3d> humanoidFromTrackingFrame() const;
  /// Terrain heightmap in H:W (frame "humanoid") when a prior was seen, else in C:W
  /// (frame "tracking").
  Heightmap heightmap(const std::optional<GridGeometry>& geometry = std::nullopt);
  /// The window's xy footprint in the heightmap's frame (heightmapFootprint of the volume).
  GridGeometry heightmapFootprint(double resolution_m) const;
  /// Terrain heightmap on `geometry` in any frame D given T_dst_CW (e.g. the simulator's world
  /// frame for evaluation against ground truth).
  Heightmap heightmapIn(const Eigen::Isometry3d& T_dst_CW, const GridGeometry& geometry, const std::string& frame);
  /// Raycast of the model from any pose (gated like every output).
  void render(const PinholeCamera& camera, const Eigen::Isometry3d& T_world_camera, RaycastImages& out) const;
  Profiler& profiler() { return profiler_; }

 private:
  void followCamera(const Eigen::Isometry3d& T_world_camera);

  FusionConfig config_;
  WindowTarget window_target_;
  mutable std::mutex mutex_;  ///< guards the volume's contents and T_HW_CW_ against readers
  bool integrated_ = false;
  TsdfVolume volume_;
  CameraTracker tracker_;
  HeightmapExtractor extractor_;
  RaycastImages model_;
  std::vector<float> model_intensity_;
  bool model_valid_ = false;
  int frames_ = 0;
  std::optional<Eigen::Isometry3d> initial_pose_;
  Eigen::Isometry3d T_world_camera_ = Eigen::Isometry3d::Identity();
  std::optional<Eigen::Isometry3d> last_prior_;
  std::optional<Eigen::Isometry3d> T_HW_CW_;
  Profiler profiler_;
};

}  // namespace footfall::fusion
