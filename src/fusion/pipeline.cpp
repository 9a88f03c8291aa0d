#include "footfall/fusion/pipeline.hpp"

#include <cmath>

#include "footfall/core/error.hpp"
#include "footfall/core/log.hpp"
#include "footfall/core/pose.hpp"

namespace footfall::fusion {

FusionPipeline::FusionPipeline(const FusionConfig& config)
    : config_(config), volume_(config), tracker_(config.tracking, config.threads) {}

void FusionPipeline::setInitialPose(const Eigen::Isometry3d& T_world_camera) {
  if (!T_world_camera.matrix().allFinite()) fail(ErrorCategory::Input, "fusion: initial pose is not finite");
  initial_pose_ = T_world_camera;
}

void FusionPipeline::followCamera(const Eigen::Isometry3d& T) {
  // Window centre: ahead of the camera along its optical axis (the terrain it looks at) and
  // offset vertically; moved in whole blocks so the ring buffer never copies voxels.
  const Eigen::Vector3d target = window_target_ ? window_target_(T)
                                                : Eigen::Vector3d(T.translation() + config_.window_ahead_m * T.linear().col(2) +
                                                                  Eigen::Vector3d(0, 0, config_.window_height_offset_m));
  if (frames_ == 0 || (target - volume_.centre()).norm() > config_.window_recenter_m) volume_.centreOn(target);
}

FrameResult FusionPipeline::process(const FusionFrame& frame) {
  frame.validate();
  FrameResult result;
  const std::string mode = config_.tracking.mode;

  // Prediction: the reference pose moved by the state estimator's frame-to-frame motion.
  Eigen::Isometry3d T_pred = T_world_camera_;
  bool prior_jump = false;
  if (frame.T_world_camera_prior && last_prior_) {
    const Eigen::Isometry3d motion = last_prior_->inverse() * *frame.T_world_camera_prior;
    const double jt = motion.translation().norm(), jr = rotationDistance(motion, Eigen::Isometry3d::Identity()) * 180 / M_PI;
    if (jt > 3 * config_.tracking.max_pose_jump_m || jr > 3 * config_.tracking.max_pose_jump_deg) {
      prior_jump = true;
      log().warn("fusion: frame t={:.3f}: state estimate jumps {:.3f} m / {:.1f} deg; frame not integrated", frame.timestamp_s, jt, jr);
    } else {
      T_pred = T_world_camera_ * motion;
    }
  }

  if (frames_ == 0) {
    result.tracking.T_world_camera = initial_pose_ ? *initial_pose_
                                     : frame.T_world_camera_prior ? *frame.T_world_camera_prior
                                                                  : Eigen::Isometry3d::Identity();
    result.tracking.status = TrackingStatus::Initial;
    if (mode != "kinematic") tracker_.prepare(frame);
  } else if (mode == "kinematic" || prior_jump) {
    result.tracking.T_world_camera = T_pred;
    result.tracking.status = TrackingStatus::Kinematic;
    if (mode != "kinematic") tracker_.prepare(frame);
  } else {
    ScopedTimer timer(profiler_, "track");
    if (!model_valid_ || model_.validCount() < 100) {
      result.tracking.T_world_camera = T_pred;
      result.tracking.status = TrackingStatus::Fallback;
      result.tracking.failure = "no model to track against";
      tracker_.prepare(frame);
    } else {
      result.tracking = tracker_.track(frame, model_, model_intensity_, T_pred, mode == "fused" && frame.T_world_camera_prior.has_value());
    }
    if (result.tracking.status == TrackingStatus::Fallback)
      log().debug("fusion: frame t={:.3f}: tracking fell back to the prediction ({})", frame.timestamp_s, result.tracking.failure);
  }
  T_world_camera_ = result.tracking.T_world_camera;
  std::optional<Eigen::Isometry3d> T_HW_CW;
  if (frame.T_world_camera_prior) {
    last_prior_ = frame.T_world_camera_prior;
    T_HW_CW = humanoidFromTracking(*frame.T_world_camera_prior, T_world_camera_);  // Eq. 1
  }

  const int valid = frame.validDepthCount(config_.min_depth_m, config_.max_depth_m);
  if (prior_jump) {
    result.skip_reason = "state-estimate pose jump";
  } else if (valid < std::max(50, frame.camera.width * frame.camera.height / 200)) {
    result.skip_reason = fmt::format("only {} valid depth pixels", valid);
    log().warn("fusion: frame t={:.3f} skipped: {}", frame.timestamp_s, result.skip_reason);
  }
  {
    // Eq. 1 and the volume change together, so a reader never pairs a new map with an old pose.
    std::lock_guard lock(mutex_);
    if (T_HW_CW) T_HW_CW_ = T_HW_CW;
    if (result.skip_reason.empty()) {
      ScopedTimer timer(profiler_, "integrate");
      followCamera(T_world_camera_);
      result.integration = volume_.integrate(frame, T_world_camera_);
      result.integrated = integrated_ = true;
    }
  }
  if (mode != "kinematic") {
    ScopedTimer timer(profiler_, "raycast");
    RaycastOptions opts = RaycastOptions::fromConfig(config_);
    // The tracking model is gated by weight only: a surface still young enough to be excluded
    // from the map outputs is already good to track against.
    opts.min_observations = std::min(config_.min_observations, 1);
    raycast(volume_, tracker_.modelCamera(frame.camera), T_world_camera_, opts, model_);
    model_intensity_ = tracker_.lastIntensity();
    model_valid_ = true;
  }
  ++frames_;
  return result;
}

bool FusionPipeline::hasMap() const {
  std::lock_guard lock(mutex_);
  return integrated_;
}

std::optional<Eigen::Isometry3d> FusionPipeline::humanoidFromTrackingFrame() const {
  std::lock_guard lock(mutex_);
  return T_HW_CW_;
}

GridGeometry FusionPipeline::heightmapFootprint(double resolution_m) const {
  std::lock_guard lock(mutex_);
  return fusion::heightmapFootprint(volume_, T_HW_CW_.value_or(Eigen::Isometry3d::Identity()), resolution_m);
}

Heightmap FusionPipeline::heightmap(const std::optional<GridGeometry>& geometry) {
  std::lock_guard lock(mutex_);
  ScopedTimer timer(profiler_, "heightmap");
  HeightmapExtractionOptions opts = HeightmapExtractionOptions::fromConfig(config_);
  opts.geometry = geometry;
  Heightmap map = extractor_.extract(volume_, T_HW_CW_.value_or(Eigen::Isometry3d::Identity()), opts);
  map.frame = T_HW_CW_ ? "humanoid" : "tracking";
  return map;
}

Heightmap FusionPipeline::heightmapIn(const Eigen::Isometry3d& T_dst_CW, const GridGeometry& geometry, const std::string& frame) {
  std::lock_guard lock(mutex_);
  ScopedTimer timer(profiler_, "heightmap");
  HeightmapExtractionOptions opts = HeightmapExtractionOptions::fromConfig(config_);
  opts.geometry = geometry;
  Heightmap map = extractor_.extract(volume_, T_dst_CW, opts);
  map.frame = frame;
  return map;
}

void FusionPipeline::render(const PinholeCamera& camera, const Eigen::Isometry3d& T_world_camera, RaycastImages& out) const {
  raycast(volume_, camera, T_world_camera, RaycastOptions::fromConfig(config_), out);
}

}  // namespace footfall::fusion
