#pragma once
// Camera tracking against the fused model (paper Sect. III-A, after Kintinuous/ICP+RGB-D
// odometry): point-to-plane ICP with projective association against the model raycast, plus a
// dense photometric term on the intensity image, solved coarse to fine by Gauss-Newton with the
// state estimator's motion as a prior. Failure gates (residual, conditioning, pose jump) make
// the caller fall back to the kinematic prediction.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "footfall/core/camera.hpp"
#include "footfall/fusion/config.hpp"
#include "footfall/fusion/frame.hpp"
#include "footfall/fusion/raycast.hpp"
#include "footfall/fusion/worker_pool.hpp"

namespace footfall::fusion {

enum class TrackingStatus {
  Initial,    ///< first frame: pose taken from the prior (or the given initial pose)
  Tracked,    ///< visual tracking passed every gate
  Fallback,   ///< visual tracking failed a gate; pose = kinematic prediction
  Kinematic,  ///< tracking mode "kinematic": the prediction is used directly
};
const char* toString(TrackingStatus status);

struct TrackingResult {
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  TrackingStatus status = TrackingStatus::Initial;
  std::string failure;  ///< which gate failed (empty when tracked)
  double residual_rms_m = 0;   ///< point-to-plane RMS of the inliers at the finest level
  double photometric_rms = 0;  ///< intensity RMS at the finest level (0 without the term)
  /// ICP correspondences / valid points that land on the model at the finest level (points
  /// projecting where the model has no surface, e.g. ground not yet seen often enough, neither
  /// confirm nor contradict the pose).
  double inlier_fraction = 0;
  double model_overlap_fraction = 0;  ///< valid points that land on the model / valid points
  double condition = 0;        ///< smallest / largest eigenvalue of the ICP Hessian
  int iterations = 0;
};

/// The gate named by a TrackingResult::failure ("residual 0.0412 m > 0.0300 m" -> "residual"):
/// its text before the first figure, for counting failures by gate.
std::string trackingGateName(const std::string& failure);

/// A tracking level's images (row-major, camera frame for vertices/normals).
struct TrackingLevel {
  PinholeCamera camera;
  std::vector<float> depth_m;
  std::vector<float> sigma_m;  ///< per-pixel depth std (block mean); empty = the frame's default
  std::vector<Eigen::Vector3f> vertex, normal;  ///< current frame, camera frame (NaN invalid)
  std::vector<float> intensity, grad_u, grad_v;  ///< empty without intensity
  // Model (reference) at this level, world frame.
  std::vector<Eigen::Vector3f> model_vertex, model_normal;
  std::vector<float> model_intensity;
};

class CameraTracker {
 public:
  CameraTracker(const FusionTrackingConfig& config, int threads);

  /// Tracking camera of level 0 for an input camera (the input reduced by 1 / image_scale).
  PinholeCamera modelCamera(const PinholeCamera& input) const;

  /// Tracks `frame` against `model` (a raycast with modelCamera(frame.camera) at the reference
  /// pose) and `model_intensity` (the reference frame's level-0 intensity, may be empty).
  /// `T_predicted` is the initial guess (reference pose composed with the prior motion);
  /// `use_prior` adds it as a Gauss-Newton prior (mode fused).
  TrackingResult track(const FusionFrame& frame, const RaycastImages& model, const std::vector<float>& model_intensity,
                       const Eigen::Isometry3d& T_predicted, bool use_prior);

  /// Level-0 intensity of the last frame given to track() or prepare() (the next reference).
  const std::vector<float>& lastIntensity() const { return levels_[0].intensity; }
  /// Builds the current frame's pyramid only (first frame, kinematic mode).
  void prepare(const FusionFrame& frame);
  const TrackingLevel& level(int l) const { return levels_[l]; }

 private:
  struct Accumulator {
    Eigen::Matrix<double, 6, 6> H;
    Eigen::Matrix<double, 6, 1> b;
    double r2 = 0, photo_r2 = 0;
    int inliers = 0, valid = 0, overlap = 0, photo_n = 0;
    void clear();
  };
  void buildModelPyramid(const RaycastImages& model, const std::vector<float>& model_intensity);
  void accumulate(int level, const Eigen::Isometry3d& T, const Eigen::Isometry3d& T_ref, bool photometric);

  FusionTrackingConfig config_;
  int factor_ = 2;
  std::vector<TrackingLevel> levels_;
  std::unique_ptr<WorkerPool> pool_;
  std::vector<Accumulator> acc_;
};

}  // namespace footfall::fusion
