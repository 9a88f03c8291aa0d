#include "footfall/stereo/chessboard.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include "footfall/core/error.hpp"
#include "footfall/stereo/matcher.hpp"

namespace footfall::stereo {

ChessboardOptions parseBoardSize(const std::string& text, double square_m) {
  ChessboardOptions o;
  const auto x = text.find_first_of("xX");
  try {
    if (x == std::string::npos) throw std::invalid_argument("no x");
    std::size_t a = 0, b = 0;
    o.inner_cols = std::stoi(text.substr(0, x), &a);
    o.inner_rows = std::stoi(text.substr(x + 1), &b);
    if (a != x || b != text.size() - x - 1) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    fail(ErrorCategory::Input, "board size must be COLSxROWS inner corners (e.g. 9x6), got '{}'", text);
  }
  if (o.inner_cols < 2 || o.inner_rows < 2 || o.inner_cols == o.inner_rows)
    fail(ErrorCategory::Input, "board needs >= 2 inner corners each way and an asymmetric size (e.g. 9x6), got '{}'", text);
  if (!(square_m > 0) || !std::isfinite(square_m)) fail(ErrorCategory::Input, "square size must be positive, got {}", square_m);
  o.square_m = square_m;
  return o;
}

std::vector<std::pair<std::filesystem::path, std::filesystem::path>> findChessboardPairFiles(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) fail(ErrorCategory::Input, "chessboard folder '{}' does not exist", dir.string());
  std::map<std::string, std::filesystem::path> left, right;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext != ".png" && ext != ".jpg" && ext != ".jpeg" && ext != ".bmp" && ext != ".tif" && ext != ".tiff" && ext != ".pgm") continue;
    if (name.rfind("left", 0) == 0) left[name.substr(4)] = entry.path();
    if (name.rfind("right", 0) == 0) right[name.substr(5)] = entry.path();
  }
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> pairs;
  for (const auto& [key, l] : left)
    if (const auto it = right.find(key); it != right.end()) pairs.emplace_back(l, it->second);
  if (pairs.empty()) fail(ErrorCategory::Input, "no left*/right* image pairs in '{}'", dir.string());
  return pairs;
}

ChessboardCalibrationResult calibrateFromChessboards(const std::vector<ChessboardPair>& pairs, const ChessboardOptions& options) {
  if (pairs.empty()) fail(ErrorCategory::Input, "no chessboard pairs given");
  const cv::Size board(options.inner_cols, options.inner_rows);
  const cv::Size size = pairs.front().left.size();
  std::vector<cv::Point3f> object;
  for (int r = 0; r < board.height; ++r)
    for (int c = 0; c < board.width; ++c)
      object.emplace_back(static_cast<float>(c * options.square_m), static_cast<float>(r * options.square_m), 0.0f);

  ChessboardCalibrationResult result;
  std::vector<std::vector<cv::Point3f>> objects;
  std::vector<std::vector<cv::Point2f>> corners_l, corners_r;
  const cv::TermCriteria subpix(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01);
  for (const auto& p : pairs) {
    const cv::Mat l = toGray8(p.left, "left"), r = toGray8(p.right, "right");
    if (l.size() != size || r.size() != size)
      fail(ErrorCategory::Input, "chessboard pair '{}' is not {} x {} like the first pair", p.name, size.width, size.height);
    std::vector<cv::Point2f> cl, cr;
    const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE;
    const bool found = cv::findChessboardCorners(l, board, cl, flags) && cv::findChessboardCorners(r, board, cr, flags);
    if (!found) {
      result.rejected.push_back(p.name);
      continue;
    }
    cv::cornerSubPix(l, cl, cv::Size(11, 11), cv::Size(-1, -1), subpix);
    cv::cornerSubPix(r, cr, cv::Size(11, 11), cv::Size(-1, -1), subpix);
    objects.push_back(object);
    corners_l.push_back(cl);
    corners_r.push_back(cr);
  }
  result.pairs_used = static_cast<int>(objects.size());
  if (result.pairs_used < 3)
    fail(ErrorCategory::Input, "the {}x{} board was found in only {} of {} pairs; at least 3 are needed", board.width, board.height,
         result.pairs_used, pairs.size());

  // Per-camera intrinsics first, then the joint refinement of intrinsics and extrinsics.
  cv::Mat K1, D1, K2, D2, R, T, E, F;
  std::vector<cv::Mat> rv, tv;
  result.left_rms_px = cv::calibrateCamera(objects, corners_l, size, K1, D1, rv, tv);
  result.right_rms_px = cv::calibrateCamera(objects, corners_r, size, K2, D2, rv, tv);
  result.rms_px = cv::stereoCalibrate(objects, corners_l, corners_r, K1, D1, K2, D2, size, R, T, E, F, cv::CALIB_USE_INTRINSIC_GUESS,
                                      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-6));

  StereoCalibration& c = result.calibration;
  c.left.width = c.right.width = size.width;
  c.left.height = c.right.height = size.height;
  cv::cv2eigen(K1, c.left.K);
  cv::cv2eigen(K2, c.right.K);
  D1 = D1.reshape(1, 1);
  D2 = D2.reshape(1, 1);
  c.left.distortion.assign(D1.begin<double>(), D1.end<double>());
  c.right.distortion.assign(D2.begin<double>(), D2.end<double>());
  Eigen::Matrix3d Re;
  Eigen::Vector3d Te;
  cv::cv2eigen(R, Re);
  cv::cv2eigen(T, Te);
  c.T_right_left = Eigen::Isometry3d::Identity();
  c.T_right_left.linear() = Re;
  c.T_right_left.translation() = Te;
  c.validate();

  // Rectification check: corresponding corners must land on the same rectified row.
  cv::Mat R1, R2, P1, P2, Q;
  cv::stereoRectify(K1, D1, K2, D2, size, R, T, R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY, 0.0);
  double sum = 0, max_dy = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < corners_l.size(); ++i) {
    std::vector<cv::Point2f> ul, ur;
    cv::undistortPoints(corners_l[i], ul, K1, D1, R1, P1);
    cv::undistortPoints(corners_r[i], ur, K2, D2, R2, P2);
    for (std::size_t j = 0; j < ul.size(); ++j) {
      const double dy = std::abs(static_cast<double>(ul[j].y) - static_cast<double>(ur[j].y));
      sum += dy;
      max_dy = std::max(max_dy, dy);
      ++n;
    }
  }
  result.mean_vertical_disparity_px = sum / static_cast<double>(n);
  result.max_vertical_disparity_px = max_dy;
  return result;
}

}  // namespace footfall::stereo
