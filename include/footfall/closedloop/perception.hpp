#pragma once
// Perception pipelines of the simulated closed loop, behind autonomy::Perception:
//   gt     — ground-truth heights of every cell the head camera has seen (an upper bound);
//   lidar  — the head's spinning laser, points accumulated into a heightmap (lidar_perception.hpp);
//   stereo — rendered stereo pair -> SGM -> speckle filter -> depth + sigma -> TSDF fusion ->
//            heightmap (the paper's pipeline);
// each at the camera rate of simulated time, reading the camera pose from the robot's recorded
// timeline. Snapshots are expressed in the state estimator's frame H:W.

#include <map>
#include <memory>
#include <mutex>
#include <optional>

#include "footfall/autonomy/interfaces.hpp"
#include "footfall/closedloop/sim_robot.hpp"
#include "footfall/core/profiler.hpp"
#include "footfall/footfall_config.hpp"
#include "footfall/fusion/pipeline.hpp"
#include "footfall/sim/render.hpp"
#include "footfall/stereo/matcher.hpp"

namespace footfall::closedloop {

/// Resamples a heightmap given in frame `src` into frame `dst` on `geometry` (nearest cell;
/// exact for translations and yaw, first-order for small roll/pitch). Observation and variance
/// layers follow the height.
Heightmap transformHeightmap(const Heightmap& map, const Eigen::Isometry3d& T_dst_src, const GridGeometry& geometry);

/// The footprint of the fusion window (fusion.volume_size_m, fusion.window_ahead_m ahead of the
/// camera along its heading) as a grid: every perception hands maps of this size to segmentation.
GridGeometry mapWindow(const Eigen::Isometry3d& T_estimate_camera, const fusion::FusionConfig& fusion, double resolution_m);

/// The cells of `full` inside `window` (same lattice); a single cell when the window misses it.
GridGeometry windowCells(const GridGeometry& full, const autonomy::MapWindow& window);

/// Fills the unobserved cells within `radius_m` of either start foot with the plane of that foot
/// (height sigma `sigma_m`, `observations` observations), the ground the legs hide at the start
/// (autonomy.start_ground_prior_radius_m). Observed cells are left as they are. Returns the
/// number of cells filled.
int fillStartGround(Heightmap& map, const autonomy::Stance& start, double radius_m, int observations, double sigma_m);

class GroundTruthPerception : public autonomy::Perception {
 public:
  GroundTruthPerception(const sim::World& world, const SimRobot& robot, const Config& config, Profiler& profiler);
  void advanceTo(double t_s) override;
  double currentTime() const override;
  std::shared_ptr<const Heightmap> snapshot() override;
  std::shared_ptr<const Heightmap> snapshotWindow(const autonomy::MapWindow& window) override;

  /// Frames skipped for a newer one (realtime only), as StereoPerception::droppedFrames.
  int droppedFrames() const;

 private:
  std::shared_ptr<const Heightmap> build(const GridGeometry& cells) const;  // caller holds mutex_

  const sim::World& world_;
  const SimRobot& robot_;
  Config config_;
  Profiler& profiler_;
  sim::StereoRenderer renderer_;
  Heightmap truth_;  ///< world frame, whole course
  mutable std::mutex mutex_;
  GridCountLayer seen_;
  int next_frame_ = 0;
  int dropped_frames_ = 0;  ///< realtime only: frames skipped for a newer one
  double time_s_ = -1.0;
  Eigen::Isometry3d T_estimate_world_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d last_camera_world_ = Eigen::Isometry3d::Identity();
};

class StereoPerception : public autonomy::Perception {
 public:
  StereoPerception(const sim::World& world, const SimRobot& robot, const Config& config, Profiler& profiler);
  ~StereoPerception() override;
  void advanceTo(double t_s) override;
  double currentTime() const override;
  /// On the simulated clock extracted from the volume when asked; with autonomy.realtime the map
  /// published after the latest frame (a liftoff does not wait for an integration in progress).
  std::shared_ptr<const Heightmap> snapshot() override;
  std::shared_ptr<const Heightmap> snapshotWindow(const autonomy::MapWindow& window) override;

  /// Fraction of pixels with a valid depth over all frames so far.
  double validDepthFraction() const;
  /// Frames not processed because a newer one had arrived meanwhile (realtime only: perception
  /// slower than the camera rate works on the newest frame, as a camera driver hands it over).
  int droppedFrames() const;
  /// Frames whose camera pose came from tracking against the model / fell back to the state
  /// estimate's motion (both 0 unless fusion.tracking.closed_loop).
  int trackedFrames() const;
  int fallbackFrames() const;
  /// Fallback frames by the tracking gate that failed ("inlier fraction", "residual",
  /// "pose jump", ...).
  std::map<std::string, int> fallbackGates() const;

 private:
  void processFrame(int frame_index, double t_s);
  /// Heightmap of the volume on `cells` (default: the whole window).
  std::shared_ptr<const Heightmap> build(const std::optional<GridGeometry>& cells);

  const sim::World& world_;
  const SimRobot& robot_;
  Config config_;
  Profiler& profiler_;
  sim::StereoRenderer renderer_;
  std::unique_ptr<stereo::Matcher> matcher_;
  mutable std::mutex mutex_;  ///< guards the clock and the counters (the pipeline guards its map)
  /// Stereo depth -> camera tracking -> TSDF -> heightmap in H:W by Eq. 1.
  fusion::FusionPipeline pipeline_;
  cv::Mat intensity_;  ///< left image in [0, 1] for the photometric tracking term
  autonomy::Stance start_stance_;  ///< state-estimator frame, for the start ground prior
  int next_frame_ = 0;
  int dropped_frames_ = 0;  ///< realtime only (droppedFrames)
  std::shared_ptr<const Heightmap> published_;  ///< realtime only: the map after the latest frame
  double time_s_ = -1.0;
  std::int64_t valid_pixels_ = 0, total_pixels_ = 0;
  int tracked_frames_ = 0, fallback_frames_ = 0;
  std::map<std::string, int> fallback_gates_;
};

}  // namespace footfall::closedloop
