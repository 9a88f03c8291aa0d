#pragma once
// Reader for Microsoft 7-Scenes RGB-D sequences (Shotton et al., CVPR 2013): per frame
// frame-NNNNNN.depth.png (uint16 millimetres, 0 and 65535 invalid), frame-NNNNNN.color.png/.jpg
// and frame-NNNNNN.pose.txt (4x4 camera-to-world, metres), plus an optional
// camera-intrinsics.txt (3x3 K; the nominal Kinect v1 K when absent).

#include <cstddef>
#include <filesystem>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "footfall/core/camera.hpp"

namespace footfall::io {

struct SevenScenesSequence {
  std::filesystem::path folder;
  PinholeCamera camera;        ///< depth camera (640x480)
  std::vector<int> frame_ids;  ///< sorted frame numbers found in the folder
  double frame_rate_hz = 30.0;
};

struct SevenScenesFrame {
  int id = 0;
  double timestamp_s = 0.0;           ///< id / frame rate (7-Scenes has no timestamps)
  cv::Mat depth_m;                    ///< CV_32F, NaN = invalid
  cv::Mat intensity;                  ///< CV_32F grey in [0, 1]; empty when not loaded or absent
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  bool has_pose = false;
};

/// Lists the frames of a 7-Scenes folder. Throws Error(Input) when the folder is missing, holds
/// no frame-*.depth.png, or camera-intrinsics.txt is malformed.
SevenScenesSequence openSevenScenes(const std::filesystem::path& folder);

/// Reads frame `index` (position in frame_ids). Throws Error(Input) naming the file for an
/// unreadable or wrongly sized depth image or a malformed pose (a missing pose file only
/// clears has_pose); a missing or unreadable colour image leaves intensity empty.
SevenScenesFrame readSevenScenesFrame(const SevenScenesSequence& sequence, std::size_t index, bool load_intensity = true);

/// Kinect v1 axial depth noise (Nguyen, Izadi, Lovell 2012): sigma_z = 0.0012 + 0.0019 (z - 0.4)^2
/// metres; NaN where the depth is NaN. CV_32F like the input.
cv::Mat kinectDepthSigma(const cv::Mat& depth_m);

}  // namespace footfall::io
