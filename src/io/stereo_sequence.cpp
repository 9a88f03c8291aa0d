#include "footfall/io/stereo_sequence.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "footfall/core/error.hpp"
#include "footfall/core/json.hpp"

namespace footfall::io {
namespace {

constexpr int kSequenceVersion = 1;

std::string frameName(int index) { return fmt::format("{:06d}.png", index); }

void writePng(const std::filesystem::path& file, const cv::Mat& image) {
  try {
    if (!cv::imwrite(file.string(), image)) fail(ErrorCategory::Io, "cannot write '{}'", file.string());
  } catch (const cv::Exception& e) {
    fail(ErrorCategory::Io, "cannot write '{}': {}", file.string(), e.what());
  }
}

cv::Mat readPng(const std::filesystem::path& file, int type, const StereoRig& rig) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) fail(ErrorCategory::Input, "stereo sequence image '{}' does not exist", file.string());
  cv::Mat m = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  if (m.empty()) fail(ErrorCategory::Input, "'{}' is not a readable image", file.string());
  if (m.type() != type) fail(ErrorCategory::Input, "'{}' has OpenCV type {}, expected {}", file.string(), m.type(), type);
  if (m.cols != rig.left.width || m.rows != rig.left.height)
    fail(ErrorCategory::Input, "'{}' is {}x{}, dataset.yaml says {}x{}", file.string(), m.cols, m.rows, rig.left.width, rig.left.height);
  return m;
}

}  // namespace

StereoSequenceWriter::StereoSequenceWriter(std::filesystem::path dir, StereoSequenceInfo info) : dir_(std::move(dir)), info_(std::move(info)) {
  namespace fs = std::filesystem;
  info_.rig.validate();
  std::error_code ec;
  if (fs::exists(dir_, ec)) {
    if (!fs::is_directory(dir_, ec)) fail(ErrorCategory::Io, "output '{}' exists and is not a folder", dir_.string());
    const bool empty = fs::directory_iterator(dir_, ec) == fs::directory_iterator();
    if (!empty && !fs::is_regular_file(dir_ / "dataset.yaml", ec))
      fail(ErrorCategory::Io, "refusing to write into '{}': it holds files but is not a footfall stereo sequence", dir_.string());
  }
  fs::create_directories(dir_ / "left", ec);
  fs::create_directories(dir_ / "right", ec);
  if (info_.has_depth_gt) fs::create_directories(dir_ / "depth_gt", ec);
  if (info_.has_self_mask) fs::create_directories(dir_ / "self_mask", ec);
  if (ec) fail(ErrorCategory::Io, "cannot create '{}': {}", dir_.string(), ec.message());
  info_.frames = 0;
}

void StereoSequenceWriter::write(const StereoSequenceFrame& f) {
  const int w = info_.rig.left.width, h = info_.rig.left.height;
  for (const cv::Mat* m : {&f.left, &f.right})
    if (m->type() != CV_8UC1 || m->cols != w || m->rows != h)
      fail(ErrorCategory::Input, "stereo frame images must be {}x{} CV_8UC1", w, h);
  const std::string name = frameName(info_.frames);
  writePng(dir_ / "left" / name, f.left);
  writePng(dir_ / "right" / name, f.right);
  if (info_.has_depth_gt) {
    if (f.depth_gt_m.type() != CV_32FC1 || f.depth_gt_m.cols != w || f.depth_gt_m.rows != h)
      fail(ErrorCategory::Input, "ground-truth depth must be {}x{} CV_32FC1", w, h);
    cv::Mat mm(h, w, CV_16UC1);
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c) {
        const float z = f.depth_gt_m.at<float>(r, c);
        mm.at<std::uint16_t>(r, c) = std::isfinite(z) && z > 0 && z < 65.5f ? static_cast<std::uint16_t>(std::lround(z * 1000.0f)) : 0;
      }
    writePng(dir_ / "depth_gt" / name, mm);
  }
  if (info_.has_self_mask) {
    if (f.self_mask.type() != CV_8UC1 || f.self_mask.cols != w || f.self_mask.rows != h)
      fail(ErrorCategory::Input, "self mask must be {}x{} CV_8UC1", w, h);
    writePng(dir_ / "self_mask" / name, f.self_mask);
  }
  gt_.emplace_back(f.timestamp_s, f.T_world_left_gt);
  estimate_.emplace_back(f.timestamp_s, f.T_world_left_estimate);
  ++info_.frames;
}

void StereoSequenceWriter::finish() {
  writeTumTrajectory(dir_ / "poses_gt.txt", gt_);
  writeTumTrajectory(dir_ / "poses_estimate.txt", estimate_);
  const PinholeCamera& c = info_.rig.left;
  YAML::Emitter y;
  y.SetDoublePrecision(12);
  y << YAML::BeginMap;
  y << YAML::Key << "footfall_stereo_sequence" << YAML::Value << kSequenceVersion;
  y << YAML::Key << "source" << YAML::Value << info_.source;
  y << YAML::Key << "course" << YAML::Value << info_.course;
  y << YAML::Key << "frame_rate_hz" << YAML::Value << info_.frame_rate_hz;
  y << YAML::Key << "frames" << YAML::Value << info_.frames;
  y << YAML::Key << "rig" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "width" << YAML::Value << c.width << YAML::Key << "height" << YAML::Value << c.height;
  y << YAML::Key << "fx" << YAML::Value << c.fx << YAML::Key << "fy" << YAML::Value << c.fy;
  y << YAML::Key << "cx" << YAML::Value << c.cx << YAML::Key << "cy" << YAML::Value << c.cy;
  y << YAML::Key << "baseline_m" << YAML::Value << info_.rig.baseline_m << YAML::EndMap;
  y << YAML::Key << "left" << YAML::Value << "left/%06d.png";
  y << YAML::Key << "right" << YAML::Value << "right/%06d.png";
  y << YAML::Key << "depth_gt" << YAML::Value << (info_.has_depth_gt ? "depth_gt/%06d.png" : "");
  y << YAML::Key << "depth_scale_m" << YAML::Value << 0.001;
  y << YAML::Key << "self_mask" << YAML::Value << (info_.has_self_mask ? "self_mask/%06d.png" : "");
  y << YAML::Key << "poses_gt" << YAML::Value << "poses_gt.txt";
  y << YAML::Key << "poses_estimate" << YAML::Value << "poses_estimate.txt";
  y << YAML::EndMap;
  writeTextFileAtomic(dir_ / "dataset.yaml", std::string(y.c_str()) + "\n");
}

StereoSequenceInfo readStereoSequenceInfo(const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / "dataset.yaml";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) fail(ErrorCategory::Input, "'{}' does not exist (not a footfall stereo sequence)", file.string());
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    fail(ErrorCategory::Input, "{}:{}: malformed YAML: {}", file.string(), e.mark.line + 1, e.msg);
  }
  auto get = [&](const YAML::Node& n, const char* key) {
    if (!n.IsMap() || !n[key]) fail(ErrorCategory::Input, "{}: missing key '{}'", file.string(), key);
    return n[key];
  };
  try {
    if (get(root, "footfall_stereo_sequence").as<int>() != kSequenceVersion)
      fail(ErrorCategory::Input, "{}: unsupported footfall_stereo_sequence version", file.string());
    StereoSequenceInfo info;
    info.source = root["source"] ? root["source"].as<std::string>() : "";
    info.course = root["course"] ? root["course"].as<std::string>() : "";
    info.frame_rate_hz = get(root, "frame_rate_hz").as<double>();
    info.frames = get(root, "frames").as<int>();
    const YAML::Node rig = get(root, "rig");
    Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
    K(0, 0) = get(rig, "fx").as<double>();
    K(1, 1) = get(rig, "fy").as<double>();
    K(0, 2) = get(rig, "cx").as<double>();
    K(1, 2) = get(rig, "cy").as<double>();
    info.rig.left = PinholeCamera::fromK(K, get(rig, "width").as<int>(), get(rig, "height").as<int>());
    info.rig.baseline_m = get(rig, "baseline_m").as<double>();
    info.has_depth_gt = root["depth_gt"] && !root["depth_gt"].as<std::string>().empty();
    info.has_self_mask = root["self_mask"] && !root["self_mask"].as<std::string>().empty();
    info.rig.validate();
    if (info.frames < 0 || !(info.frame_rate_hz > 0)) fail(ErrorCategory::Input, "{}: frames and frame_rate_hz must be positive", file.string());
    return info;
  } catch (const YAML::Exception& e) {
    fail(ErrorCategory::Input, "{}:{}: bad value: {}", file.string(), e.mark.line + 1, e.msg);
  } catch (const Error& e) {
    if (std::string(e.what()).find(file.string()) != std::string::npos) throw;
    fail(ErrorCategory::Input, "{}: {}", file.string(), e.what());
  }
}

StereoSequenceFrame readStereoSequenceFrame(const std::filesystem::path& dir, const StereoSequenceInfo& info, int index) {
  if (index < 0 || index >= info.frames) fail(ErrorCategory::Input, "frame {} out of range (sequence has {})", index, info.frames);
  StereoSequenceFrame f;
  const std::string name = frameName(index);
  f.left = readPng(dir / "left" / name, CV_8UC1, info.rig);
  f.right = readPng(dir / "right" / name, CV_8UC1, info.rig);
  if (info.has_depth_gt) {
    const cv::Mat mm = readPng(dir / "depth_gt" / name, CV_16UC1, info.rig);
    f.depth_gt_m = cv::Mat(mm.rows, mm.cols, CV_32FC1);
    for (int r = 0; r < mm.rows; ++r)
      for (int c = 0; c < mm.cols; ++c) {
        const std::uint16_t v = mm.at<std::uint16_t>(r, c);
        f.depth_gt_m.at<float>(r, c) = v ? v * 0.001f : std::numeric_limits<float>::quiet_NaN();
      }
  }
  if (info.has_self_mask) f.self_mask = readPng(dir / "self_mask" / name, CV_8UC1, info.rig);
  const auto gt = readTumTrajectory(dir / "poses_gt.txt");
  const auto est = readTumTrajectory(dir / "poses_estimate.txt");
  if (static_cast<int>(gt.size()) != info.frames || static_cast<int>(est.size()) != info.frames)
    fail(ErrorCategory::Input, "{}: trajectories have {} / {} poses for {} frames", dir.string(), gt.size(), est.size(), info.frames);
  f.timestamp_s = gt[static_cast<std::size_t>(index)].first;
  f.T_world_left_gt = gt[static_cast<std::size_t>(index)].second;
  f.T_world_left_estimate = est[static_cast<std::size_t>(index)].second;
  return f;
}

void writeTumTrajectory(const std::filesystem::path& file, const std::vector<std::pair<double, Eigen::Isometry3d>>& poses) {
  std::string out = "# timestamp tx ty tz qx qy qz qw (left camera, OpenCV frame, in the world)\n";
  for (const auto& [t, T] : poses) {
    const Eigen::Quaterniond q(T.linear());
    const Eigen::Vector3d p = T.translation();
    out += fmt::format("{:.6f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f}\n", t, p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w());
  }
  writeTextFileAtomic(file, out);
}

std::vector<std::pair<double, Eigen::Isometry3d>> readTumTrajectory(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) fail(ErrorCategory::Input, "cannot open trajectory '{}'", file.string());
  std::vector<std::pair<double, Eigen::Isometry3d>> poses;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    double v[8];
    for (double& x : v)
      if (!(s >> x) || !std::isfinite(x)) fail(ErrorCategory::Input, "{}:{}: expected 8 numbers 'timestamp tx ty tz qx qy qz qw'", file.string(), line_no);
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 1e-3) fail(ErrorCategory::Input, "{}:{}: quaternion is not unit length", file.string(), line_no);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = q.normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    poses.emplace_back(v[0], T);
  }
  return poses;
}

}  // namespace footfall::io
