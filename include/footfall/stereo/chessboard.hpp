#pragma once
// Stereo calibration from chessboard image pairs (OpenCV findChessboardCorners +
// calibrateCamera + stereoCalibrate), with the two numbers that say whether it worked: the RMS
// reprojection error and the rectification's vertical disparity on the calibration corners.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "footfall/stereo/calibration.hpp"

namespace footfall::stereo {

struct ChessboardOptions {
  int inner_cols = 9;        ///< inner corners per row
  int inner_rows = 6;        ///< inner corners per column
  double square_m = 0.025;   ///< square edge
};
/// "9x6" -> {9, 6}; Error(Input) for anything else.
ChessboardOptions parseBoardSize(const std::string& text, double square_m);

struct ChessboardPair {
  std::string name;          ///< for reports (e.g. the file stem)
  cv::Mat left, right;       ///< 8-bit grey or BGR
};

struct ChessboardCalibrationResult {
  StereoCalibration calibration;
  double rms_px = 0.0;                    ///< stereoCalibrate RMS reprojection error
  double left_rms_px = 0.0, right_rms_px = 0.0;  ///< per-camera calibrateCamera RMS
  double mean_vertical_disparity_px = 0.0;  ///< mean |y_l - y_r| of rectified corners
  double max_vertical_disparity_px = 0.0;
  int pairs_used = 0;
  std::vector<std::string> rejected;      ///< pairs where the board was not found in both images
};

/// Throws Error(Input) if the images differ in size, or fewer than 3 pairs show the board.
ChessboardCalibrationResult calibrateFromChessboards(const std::vector<ChessboardPair>& pairs, const ChessboardOptions& options);

/// Pairs left*/right* image files of a folder by the rest of their name (left01.jpg with
/// right01.jpg), sorted. Throws Error(Input) for a missing folder or no pairs.
std::vector<std::pair<std::filesystem::path, std::filesystem::path>> findChessboardPairFiles(const std::filesystem::path& dir);

}  // namespace footfall::stereo
