#pragma once
// Stereo calibration: two pinhole cameras with radial-tangential distortion and the rigid
// transform between them, in the file formats a stereo head's calibration usually comes in.
//
// Formats (read and write):
//  - OpenCV FileStorage YAML as written by OpenCV's stereo_calib sample: image_size, M1, D1,
//    M2, D2, R, T (R, T map left-camera coordinates into the right camera frame).
//  - ROS sensor_msgs/CameraInfo YAML, one file per camera (camera_matrix, distortion_coefficients,
//    rectification_matrix, projection_matrix; the right P carries Tx = -fx' * B).
//  - Kalibr camchain YAML (cam0/cam1 with intrinsics, distortion_coeffs, resolution, and
//    cam1.T_cn_cnm1 mapping cam0 coordinates into cam1).
//  - The footfall dataset.yaml `rig:` block (see datasetRigYaml()).
//  - EuRoC sensor.yaml pairs (read only: T_BS per camera, intrinsics, distortion).

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "footfall/core/camera.hpp"

namespace footfall::stereo {

struct CameraCalibration {
  int width = 0;
  int height = 0;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  /// OpenCV order: k1, k2, p1, p2[, k3[, k4, k5, k6]]; empty = no distortion.
  std::vector<double> distortion;

  static CameraCalibration fromPinhole(const PinholeCamera& camera);
  PinholeCamera pinhole() const { return PinholeCamera::fromK(K, width, height); }
  bool hasDistortion() const;
  /// Throws Error(Input) naming `what` for non-positive sizes/focal lengths, non-finite values or
  /// a distortion vector whose length OpenCV does not accept (0, 4, 5, 8).
  void validate(const std::string& what) const;
};

struct StereoCalibration {
  CameraCalibration left;
  CameraCalibration right;
  /// Maps left-camera coordinates into the right camera frame (OpenCV's R, T).
  Eigen::Isometry3d T_right_left = Eigen::Isometry3d::Identity();

  /// A rectified rig: the right camera is the left one shifted by `baseline_m` along +x.
  static StereoCalibration fromRig(const StereoRig& rig);
  double baselineM() const { return T_right_left.translation().norm(); }
  /// True when the pair is already rectified: no distortion, identical K and size, R = I and
  /// T along -x (tolerances: 1e-6 rad, 1e-6 relative, 1e-3 px).
  bool isRectified() const;
  /// Rectified rig of an already-rectified calibration (Error(Input) if !isRectified()).
  StereoRig rectifiedRig() const;
  void validate() const;
};

enum class CalibrationFormat { Auto, OpenCv, Ros, Kalibr, Dataset, Euroc };
CalibrationFormat calibrationFormatFromName(const std::string& name);  ///< "opencv", "ros", ...

/// Reads a calibration. `source` is a file (OpenCV, Kalibr, dataset.yaml with a rig block),
/// "left.yaml,right.yaml" (ROS camera_info pair), or a EuRoC mav0 folder (cam0/sensor.yaml,
/// cam1/sensor.yaml). Auto detects the format from the content. Errors name file and key.
StereoCalibration readCalibration(const std::string& source, CalibrationFormat format = CalibrationFormat::Auto);
/// Writes in `format` (not Euroc, not Auto). For Ros, `target` is "left.yaml,right.yaml".
void writeCalibration(const std::string& target, const StereoCalibration& calib, CalibrationFormat format);

StereoCalibration readOpenCvCalibration(const std::filesystem::path& file);
void writeOpenCvCalibration(const std::filesystem::path& file, const StereoCalibration& calib);
StereoCalibration readRosCameraInfo(const std::filesystem::path& left_file, const std::filesystem::path& right_file);
/// Writes both camera_info files; rectification (R, P) is computed with stereoRectify.
void writeRosCameraInfo(const std::filesystem::path& left_file, const std::filesystem::path& right_file,
                        const StereoCalibration& calib);
StereoCalibration readKalibrCamchain(const std::filesystem::path& file);
void writeKalibrCamchain(const std::filesystem::path& file, const StereoCalibration& calib);
StereoCalibration readEurocCalibration(const std::filesystem::path& cam0_sensor_yaml, const std::filesystem::path& cam1_sensor_yaml);
/// T_BS of a EuRoC sensor.yaml: the camera's pose in the body (IMU) frame, the frame EuRoC's
/// ground truth is given in. Throws Error(Input) naming the file for a missing or bad T_BS.
Eigen::Isometry3d readEurocBodyFromSensor(const std::filesystem::path& sensor_yaml);

/// The dataset.yaml rig block. A rectified rig uses the flat form of docs/formats.md (the
/// footfall stereo sequence):
///   rig: {width: W, height: H, fx: .., fy: .., cx: .., cy: .., baseline_m: B}
/// An unrectified one (read by the stereo module only) gives both cameras and the extrinsics:
///   rig:
///     left:  {resolution: [w, h], intrinsics: [fx, fy, cx, cy], distortion: [k1, k2, p1, p2, k3]}
///     right: {resolution: [w, h], intrinsics: [...], distortion: [...]}
///     T_right_left: [16 numbers, row-major 4x4]
std::string datasetRigYaml(const StereoCalibration& calib);
/// Reads the `rig` key of a dataset.yaml (other keys are ignored: they belong to the dataset).
StereoCalibration readDatasetRig(const std::filesystem::path& file);
/// Writes a file holding only the rig block.
void writeDatasetRig(const std::filesystem::path& file, const StereoCalibration& calib);

}  // namespace footfall::stereo
