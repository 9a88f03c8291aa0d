#include "footfall/io/seven_scenes.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "footfall/core/error.hpp"

namespace footfall::io {
namespace {

std::filesystem::path framePath(const SevenScenesSequence& s, int id, const char* suffix) {
  char name[64];
  std::snprintf(name, sizeof name, "frame-%06d.%s", id, suffix);
  return s.folder / name;
}

std::vector<double> readNumbers(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) fail(ErrorCategory::Input, "7-Scenes: cannot read '{}'", file.string());
  std::vector<double> values;
  std::string token;
  while (in >> token) {
    try {
      std::size_t used = 0;
      const double v = std::stod(token, &used);
      if (used != token.size() || !std::isfinite(v)) throw std::invalid_argument(token);
      values.push_back(v);
    } catch (const std::exception&) {
      fail(ErrorCategory::Input, "7-Scenes: '{}' holds a non-number '{}'", file.string(), token);
    }
  }
  return values;
}

}  // namespace

SevenScenesSequence openSevenScenes(const std::filesystem::path& folder) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) fail(ErrorCategory::Input, "7-Scenes folder '{}' does not exist", folder.string());
  SevenScenesSequence s;
  s.folder = folder;
  const std::regex pattern(R"(frame-(\d+)\.depth\.png)");
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    std::smatch m;
    const std::string name = entry.path().filename().string();
    if (std::regex_match(name, m, pattern)) s.frame_ids.push_back(std::stoi(m[1].str()));
  }
  if (s.frame_ids.empty()) fail(ErrorCategory::Input, "'{}' holds no 7-Scenes frames (frame-NNNNNN.depth.png)", folder.string());
  std::sort(s.frame_ids.begin(), s.frame_ids.end());
  Eigen::Matrix3d K;
  K << 585, 0, 320, 0, 585, 240, 0, 0, 1;  // nominal Kinect v1 depth intrinsics used by 7-Scenes
  const auto intrinsics = folder / "camera-intrinsics.txt";
  if (std::filesystem::exists(intrinsics)) {
    const auto v = readNumbers(intrinsics);
    if (v.size() != 9) fail(ErrorCategory::Input, "7-Scenes: '{}' must hold a 3x3 matrix, found {} numbers", intrinsics.string(), v.size());
    for (int i = 0; i < 9; ++i) K(i / 3, i % 3) = v[i];
  }
  s.camera = PinholeCamera::fromK(K, 640, 480);
  return s;
}

SevenScenesFrame readSevenScenesFrame(const SevenScenesSequence& s, std::size_t index, bool load_intensity) {
  if (index >= s.frame_ids.size()) fail(ErrorCategory::Input, "7-Scenes: frame index {} out of range (sequence has {})", index, s.frame_ids.size());
  SevenScenesFrame f;
  f.id = s.frame_ids[index];
  f.timestamp_s = f.id / s.frame_rate_hz;
  const auto depth_file = framePath(s, f.id, "depth.png");
  const cv::Mat raw = cv::imread(depth_file.string(), cv::IMREAD_UNCHANGED);
  if (raw.empty()) fail(ErrorCategory::Input, "7-Scenes: cannot read depth image '{}'", depth_file.string());
  if (raw.type() != CV_16UC1) fail(ErrorCategory::Input, "7-Scenes: '{}' is not a 16-bit single-channel PNG", depth_file.string());
  if (raw.cols != s.camera.width || raw.rows != s.camera.height)
    fail(ErrorCategory::Input, "7-Scenes: '{}' is {}x{}, expected {}x{}", depth_file.string(), raw.cols, raw.rows, s.camera.width, s.camera.height);
  f.depth_m.create(raw.rows, raw.cols, CV_32F);
  for (int v = 0; v < raw.rows; ++v) {
    const auto* in = raw.ptr<std::uint16_t>(v);
    auto* out = f.depth_m.ptr<float>(v);
    for (int u = 0; u < raw.cols; ++u) out[u] = (in[u] == 0 || in[u] == 65535) ? NAN : in[u] * 0.001f;
  }
  const auto pose_file = framePath(s, f.id, "pose.txt");
  if (std::filesystem::exists(pose_file)) {
    const auto v = readNumbers(pose_file);
    if (v.size() != 16) fail(ErrorCategory::Input, "7-Scenes: '{}' must hold a 4x4 matrix, found {} numbers", pose_file.string(), v.size());
    Eigen::Matrix4d M;
    for (int i = 0; i < 16; ++i) M(i / 4, i % 4) = v[i];
    if (std::abs(M(3, 3) - 1) > 1e-6 || M.row(3).head<3>().norm() > 1e-6 ||
        (M.topLeftCorner<3, 3>().transpose() * M.topLeftCorner<3, 3>() - Eigen::Matrix3d::Identity()).norm() > 1e-3)
      fail(ErrorCategory::Input, "7-Scenes: '{}' is not a rigid transform", pose_file.string());
    f.T_world_camera.matrix() = M;
    f.T_world_camera.linear() = Eigen::Quaterniond(M.topLeftCorner<3, 3>()).normalized().toRotationMatrix();
    f.has_pose = true;
  }
  if (load_intensity) {
    for (const char* suffix : {"color.png", "color.jpg"}) {
      const auto file = framePath(s, f.id, suffix);
      if (!std::filesystem::exists(file)) continue;
      const cv::Mat bgr = cv::imread(file.string(), cv::IMREAD_COLOR);
      if (bgr.empty() || bgr.cols != raw.cols || bgr.rows != raw.rows) break;
      f.intensity.create(bgr.rows, bgr.cols, CV_32F);
      for (int v = 0; v < bgr.rows; ++v) {
        const auto* in = bgr.ptr<cv::Vec3b>(v);
        auto* out = f.intensity.ptr<float>(v);
        for (int u = 0; u < bgr.cols; ++u) out[u] = (0.114f * in[u][0] + 0.587f * in[u][1] + 0.299f * in[u][2]) / 255.0f;
      }
      break;
    }
  }
  return f;
}

cv::Mat kinectDepthSigma(const cv::Mat& depth_m) {
  if (depth_m.type() != CV_32FC1) fail(ErrorCategory::Input, "kinectDepthSigma: depth must be CV_32FC1");
  cv::Mat sigma(depth_m.size(), CV_32F);
  for (int v = 0; v < depth_m.rows; ++v) {
    const float* in = depth_m.ptr<float>(v);
    float* out = sigma.ptr<float>(v);
    for (int u = 0; u < depth_m.cols; ++u) {
      const float dz = in[u] - 0.4f;
      out[u] = in[u] == in[u] ? 0.0012f + 0.0019f * dz * dz : NAN;
    }
  }
  return sigma;
}

}  // namespace footfall::io
