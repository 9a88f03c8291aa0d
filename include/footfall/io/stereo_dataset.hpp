#pragma once
// Readers for the stereo benchmark and dataset files the stereo module is evaluated on:
// Middlebury PFM disparity and calib.txt (MiddEval3), and EuRoC's per-camera data.csv listing.
// Calibration files proper (OpenCV, ROS, Kalibr, EuRoC sensor.yaml) are read by
// footfall/stereo/calibration.hpp.

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace footfall::io {

/// Reads a greyscale PFM ("Pf") as CV_32F with row 0 at the top (PFM stores bottom-up).
/// Little- and big-endian files are accepted; infinities (Middlebury's "unknown") are kept.
/// Throws Error(Input) for a missing file, a colour PFM, a bad header or a short payload.
cv::Mat readPfm(const std::filesystem::path& file);
/// Writes a CV_32FC1 image as little-endian PFM (atomic: temporary file + rename).
void writePfm(const std::filesystem::path& file, const cv::Mat& image);

/// MiddEval3 calib.txt: two rectified cameras that may differ in cx (doffs = cx1 - cx0), the
/// baseline in mm, and the disparity range. Depth: Z[mm] = baseline_mm * f / (d + doffs).
struct MiddleburyCalib {
  Eigen::Matrix3d cam0 = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d cam1 = Eigen::Matrix3d::Identity();
  double doffs_px = 0.0;
  double baseline_mm = 0.0;
  int width = 0, height = 0;
  int ndisp = 0;
  int vmin = 0, vmax = 0;
};
/// Parses calib.txt tolerating extra whitespace around '=', ';' and brackets. Throws
/// Error(Input) naming the file and the missing or malformed key.
MiddleburyCalib readMiddleburyCalib(const std::filesystem::path& file);

/// One row of a EuRoC cam<i>/data.csv: timestamp and image path (absolute, resolved against
/// the data/ folder beside the csv). Rows whose image is missing are dropped when
/// `existing_only` (the micro slice lists frames that were not shipped).
struct EurocFrame {
  std::int64_t timestamp_ns = 0;
  std::filesystem::path image;
};
std::vector<EurocFrame> readEurocCameraCsv(const std::filesystem::path& csv_file, bool existing_only = true);

/// Pairs cam0 and cam1 frames of a EuRoC mav0 folder by identical timestamp (the VI-Sensor
/// triggers both cameras together). Throws Error(Input) if the folder is not a EuRoC layout.
struct EurocStereoFrame {
  std::int64_t timestamp_ns = 0;
  std::filesystem::path left, right;
};
std::vector<EurocStereoFrame> readEurocStereoFrames(const std::filesystem::path& mav0_dir);

/// EuRoC ground truth, state_groundtruth_estimate0/data.csv (timestamp [ns], p [m], q [w x y z],
/// then velocities and biases, ignored): body (IMU) poses in the world, time in seconds. An empty
/// file gives none; a malformed row is an Error(Input) naming file and line.
std::vector<std::pair<double, Eigen::Isometry3d>> readEurocGroundTruthCsv(const std::filesystem::path& csv_file);

}  // namespace footfall::io
