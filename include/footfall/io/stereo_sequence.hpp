#pragma once
// footfall stereo sequence on disk (docs/formats.md, "Stereo sequence"): dataset.yaml with the
// rectified rig, rectified left/right PNGs, optional ground-truth depth (uint16 mm) and robot
// self-masks, and TUM-format trajectories of the left camera (ground truth and estimate).

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "footfall/core/camera.hpp"

namespace footfall::io {

struct StereoSequenceInfo {
  StereoRig rig;                ///< rectified: both cameras share K
  double frame_rate_hz = 10.0;
  std::string course;           ///< course name (simulated data), empty otherwise
  std::string source = "footfall sim";
  int frames = 0;
  bool has_depth_gt = false;
  bool has_self_mask = false;
};

struct StereoSequenceFrame {
  double timestamp_s = 0.0;
  cv::Mat left, right;          ///< CV_8UC1
  cv::Mat depth_gt_m;           ///< CV_32FC1 metres (NaN / 0 = none), optional
  cv::Mat self_mask;            ///< CV_8UC1 (255 = robot), optional
  Eigen::Isometry3d T_world_left_gt = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_world_left_estimate = Eigen::Isometry3d::Identity();
};

/// Writes a sequence frame by frame. Creates `dir`; refuses (Error(Io)) a folder that holds
/// files but no footfall dataset.yaml. finish() writes dataset.yaml and the trajectories.
class StereoSequenceWriter {
 public:
  StereoSequenceWriter(std::filesystem::path dir, StereoSequenceInfo info);
  void write(const StereoSequenceFrame& frame);
  void finish();
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  StereoSequenceInfo info_;
  std::vector<std::pair<double, Eigen::Isometry3d>> gt_, estimate_;
};

/// Reads dataset.yaml; errors name the file and the bad key.
StereoSequenceInfo readStereoSequenceInfo(const std::filesystem::path& dir);
/// Reads frame `index` (images, depth/mask when present, poses).
StereoSequenceFrame readStereoSequenceFrame(const std::filesystem::path& dir, const StereoSequenceInfo& info, int index);

/// TUM trajectory: "timestamp tx ty tz qx qy qz qw" per line, '#' comments.
void writeTumTrajectory(const std::filesystem::path& file, const std::vector<std::pair<double, Eigen::Isometry3d>>& poses);
std::vector<std::pair<double, Eigen::Isometry3d>> readTumTrajectory(const std::filesystem::path& file);

}  // namespace footfall::io
