#include "footfall/stereo/calibration.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <yaml-cpp/yaml.h>

#include "footfall/core/error.hpp"
#include "footfall/core/json.hpp"

namespace footfall::stereo {
namespace {

namespace fs = std::filesystem;

bool finite(const Eigen::MatrixXd& m) { return m.allFinite(); }

std::string readText(const fs::path& file, const char* what) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) fail(ErrorCategory::Input, "{} '{}' does not exist", what, file.string());
  std::ifstream in(file, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// yaml-cpp rejects OpenCV's "%YAML:1.0" directive (EuRoC files carry it); drop that line.
std::string stripOpenCvDirective(std::string text) {
  if (text.rfind("%YAML", 0) == 0) {
    const auto nl = text.find('\n');
    text = nl == std::string::npos ? std::string() : text.substr(nl + 1);
    if (text.rfind("---", 0) == 0) {
      const auto nl2 = text.find('\n');
      text = nl2 == std::string::npos ? std::string() : text.substr(nl2 + 1);
    }
  }
  return text;
}

YAML::Node loadYaml(const fs::path& file, const char* what) {
  const std::string text = stripOpenCvDirective(readText(file, what));
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail(ErrorCategory::Input, "{}:{}: malformed YAML: {}", file.string(), e.mark.line + 1, e.msg);
  }
}

YAML::Node need(const YAML::Node& node, const char* key, const fs::path& file, const std::string& where = {}) {
  if (!node.IsMap() || !node[key])
    fail(ErrorCategory::Input, "{}: missing key '{}{}'", file.string(), where.empty() ? "" : where + ".", key);
  return node[key];
}

std::vector<double> numbers(const YAML::Node& node, const fs::path& file, const std::string& key) {
  if (!node.IsSequence()) fail(ErrorCategory::Input, "{}:{}: '{}' must be a list of numbers", file.string(), node.Mark().line + 1, key);
  std::vector<double> v;
  for (const auto& item : node) {
    if (item.IsSequence()) {  // Kalibr writes 4x4 matrices as nested lists
      for (const double x : numbers(item, file, key)) v.push_back(x);
      continue;
    }
    try {
      v.push_back(item.as<double>());
    } catch (const YAML::Exception&) {
      fail(ErrorCategory::Input, "{}:{}: '{}' must be a list of numbers", file.string(), item.Mark().line + 1, key);
    }
    if (!std::isfinite(v.back())) fail(ErrorCategory::Input, "{}: '{}' holds a non-finite value", file.string(), key);
  }
  return v;
}

std::vector<double> numbers(const YAML::Node& node, const fs::path& file, const std::string& key, std::size_t expected) {
  auto v = numbers(node, file, key);
  if (v.size() != expected)
    fail(ErrorCategory::Input, "{}: '{}' must hold {} numbers, has {}", file.string(), key, expected, v.size());
  return v;
}

int integer(const YAML::Node& node, const fs::path& file, const std::string& key) {
  try {
    return node.as<int>();
  } catch (const YAML::Exception&) {
    fail(ErrorCategory::Input, "{}:{}: '{}' must be an integer", file.string(), node.Mark().line + 1, key);
  }
}

/// ROS / OpenCV-style {rows, cols, data} matrix node.
Eigen::MatrixXd rosMatrix(const YAML::Node& parent, const char* key, int rows, int cols, const fs::path& file) {
  const YAML::Node node = need(parent, key, file);
  const auto data = numbers(need(node, "data", file, key), file, std::string(key) + ".data");
  if (rows > 0 && data.size() != static_cast<std::size_t>(rows * cols))
    fail(ErrorCategory::Input, "{}: '{}' must be {} x {}, has {} values", file.string(), key, rows, cols, data.size());
  if (rows <= 0) {
    rows = 1;
    cols = static_cast<int>(data.size());
  }
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < rows * cols; ++i) m(i / cols, i % cols) = data[static_cast<std::size_t>(i)];
  return m;
}

Eigen::Matrix3d kFromIntrinsics(const std::vector<double>& v) {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  K(0, 0) = v[0];
  K(1, 1) = v[1];
  K(0, 2) = v[2];
  K(1, 2) = v[3];
  return K;
}

Eigen::Isometry3d isometryFrom16(const std::vector<double>& v, const fs::path& file, const std::string& key) {
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = v[static_cast<std::size_t>(i)];
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-4 || std::abs(R.determinant() - 1.0) > 1e-4 ||
      (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9)
    fail(ErrorCategory::Input, "{}: '{}' is not a rigid transform (rotation not orthonormal or last row not 0 0 0 1)", file.string(), key);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // Re-orthonormalise: calibration files carry 9-12 significant digits.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  T.linear() = svd.matrixU() * svd.matrixV().transpose();
  T.translation() = m.topRightCorner<3, 1>();
  return T;
}

std::string list(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += fmt::format("{}{}", i ? ", " : "", v[i]);
  return s + "]";
}

std::string list(const Eigen::MatrixXd& m) {
  std::vector<double> v;
  for (int r = 0; r < m.rows(); ++r)
    for (int c = 0; c < m.cols(); ++c) v.push_back(m(r, c));
  return list(v);
}

std::vector<double> intrinsicsOf(const CameraCalibration& c) { return {c.K(0, 0), c.K(1, 1), c.K(0, 2), c.K(1, 2)}; }

void requireZeroSkew(const CameraCalibration& c, const std::string& format) {
  if (std::abs(c.K(0, 1)) > 1e-12)
    fail(ErrorCategory::Input, "{} cannot store a camera matrix with skew {}", format, c.K(0, 1));
}

struct RectifyMats {
  cv::Mat R1, R2, P1, P2, Q;
};

RectifyMats rectifyMats(const StereoCalibration& calib) {
  cv::Mat K1, K2, R, T;
  cv::eigen2cv(calib.left.K, K1);
  cv::eigen2cv(calib.right.K, K2);
  Eigen::Matrix3d Rm = calib.T_right_left.linear();
  Eigen::Vector3d Tm = calib.T_right_left.translation();
  cv::eigen2cv(Rm, R);
  cv::eigen2cv(Tm, T);
  cv::Mat D1(calib.left.distortion, true), D2(calib.right.distortion, true);
  RectifyMats m;
  cv::stereoRectify(K1, D1.reshape(1, 1), K2, D2.reshape(1, 1), cv::Size(calib.left.width, calib.left.height), R, T, m.R1, m.R2, m.P1,
                    m.P2, m.Q, cv::CALIB_ZERO_DISPARITY, 0.0);
  return m;
}

Eigen::MatrixXd toEigen(const cv::Mat& m) {
  Eigen::MatrixXd e;
  cv::cv2eigen(m, e);
  return e;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
CameraCalibration CameraCalibration::fromPinhole(const PinholeCamera& camera) {
  CameraCalibration c;
  c.width = camera.width;
  c.height = camera.height;
  c.K = camera.K();
  return c;
}

bool CameraCalibration::hasDistortion() const {
  for (const double d : distortion)
    if (d != 0.0) return true;
  return false;
}

void CameraCalibration::validate(const std::string& what) const {
  if (width <= 0 || height <= 0) fail(ErrorCategory::Input, "{}: image size must be positive, got {} x {}", what, width, height);
  if (!finite(K) || !(K(0, 0) > 0) || !(K(1, 1) > 0))
    fail(ErrorCategory::Input, "{}: camera matrix needs positive finite focal lengths", what);
  if ((K.row(2) - Eigen::RowVector3d(0, 0, 1)).norm() > 1e-12 || K(1, 0) != 0.0)
    fail(ErrorCategory::Input, "{}: camera matrix must have the form [fx s cx; 0 fy cy; 0 0 1]", what);
  const std::size_t n = distortion.size();
  if (n != 0 && n != 4 && n != 5 && n != 8)
    fail(ErrorCategory::Input, "{}: distortion must have 0, 4, 5 or 8 coefficients, has {}", what, n);
  for (const double d : distortion)
    if (!std::isfinite(d)) fail(ErrorCategory::Input, "{}: distortion holds a non-finite value", what);
}

StereoCalibration StereoCalibration::fromRig(const StereoRig& rig) {
  rig.validate();
  StereoCalibration c;
  c.left = CameraCalibration::fromPinhole(rig.left);
  c.right = c.left;
  c.T_right_left.translation() = Eigen::Vector3d(-rig.baseline_m, 0, 0);
  return c;
}

bool StereoCalibration::isRectified() const {
  if (left.hasDistortion() || right.hasDistortion()) return false;
  if (left.width != right.width || left.height != right.height) return false;
  if ((left.K - right.K).cwiseAbs().maxCoeff() > 1e-3) return false;
  const Eigen::AngleAxisd aa(T_right_left.linear());
  if (std::abs(aa.angle()) > 1e-6) return false;
  const Eigen::Vector3d t = T_right_left.translation();
  return t.x() < 0 && std::hypot(t.y(), t.z()) <= 1e-6 * std::abs(t.x());
}

StereoRig StereoCalibration::rectifiedRig() const {
  if (!isRectified()) fail(ErrorCategory::Input, "calibration is not rectified; rectify it first");
  StereoRig rig;
  rig.left = left.pinhole();
  rig.baseline_m = -T_right_left.translation().x();
  rig.validate();
  return rig;
}

void StereoCalibration::validate() const {
  left.validate("left camera");
  right.validate("right camera");
  if (left.width != right.width || left.height != right.height)
    fail(ErrorCategory::Input, "left and right cameras differ in size: {} x {} vs {} x {}", left.width, left.height, right.width,
         right.height);
  if (!T_right_left.matrix().allFinite()) fail(ErrorCategory::Input, "stereo extrinsics hold non-finite values");
  if (!(baselineM() > 1e-6)) fail(ErrorCategory::Input, "stereo baseline must be positive, got {} m", baselineM());
}

CalibrationFormat calibrationFormatFromName(const std::string& name) {
  if (name == "auto") return CalibrationFormat::Auto;
  if (name == "opencv") return CalibrationFormat::OpenCv;
  if (name == "ros") return CalibrationFormat::Ros;
  if (name == "kalibr") return CalibrationFormat::Kalibr;
  if (name == "dataset") return CalibrationFormat::Dataset;
  if (name == "euroc") return CalibrationFormat::Euroc;
  fail(ErrorCategory::Input, "unknown calibration format '{}' (auto, opencv, ros, kalibr, dataset, euroc)", name);
}

// --- OpenCV FileStorage ------------------------------------------------------------------------
StereoCalibration readOpenCvCalibration(const fs::path& file) {
  readText(file, "calibration file");  // existence check with a clear message
  cv::FileStorage fsr;
  try {
    fsr.open(file.string(), cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    fail(ErrorCategory::Input, "{}: not an OpenCV FileStorage file: {}", file.string(), e.what());
  }
  if (!fsr.isOpened()) fail(ErrorCategory::Input, "{}: not an OpenCV FileStorage file", file.string());
  auto mat = [&](const char* key, int rows, int cols) {
    cv::Mat m;
    try {
      fsr[key] >> m;
    } catch (const cv::Exception&) {
      fail(ErrorCategory::Input, "{}: '{}' is not a matrix", file.string(), key);
    }
    if (m.empty()) fail(ErrorCategory::Input, "{}: missing key '{}'", file.string(), key);
    m.convertTo(m, CV_64F);
    if (rows > 0 && (m.rows != rows || m.cols != cols))
      fail(ErrorCategory::Input, "{}: '{}' must be {} x {}, is {} x {}", file.string(), key, rows, cols, m.rows, m.cols);
    return m;
  };
  StereoCalibration c;
  int w = 0, h = 0;
  if (!fsr["image_width"].empty() && !fsr["image_height"].empty()) {
    w = static_cast<int>(fsr["image_width"]);
    h = static_cast<int>(fsr["image_height"]);
  } else if (!fsr["image_size"].empty()) {
    cv::Size s;
    fsr["image_size"] >> s;
    w = s.width;
    h = s.height;
  } else {
    fail(ErrorCategory::Input, "{}: missing key 'image_width'/'image_height' (or 'image_size')", file.string());
  }
  c.left.width = c.right.width = w;
  c.left.height = c.right.height = h;
  c.left.K = toEigen(mat("M1", 3, 3));
  c.right.K = toEigen(mat("M2", 3, 3));
  const cv::Mat D1 = mat("D1", -1, -1), D2 = mat("D2", -1, -1);
  c.left.distortion.assign(D1.begin<double>(), D1.end<double>());
  c.right.distortion.assign(D2.begin<double>(), D2.end<double>());
  Eigen::Matrix3d R = toEigen(mat("R", 3, 3));
  const cv::Mat T = mat("T", -1, -1);
  if (T.total() != 3) fail(ErrorCategory::Input, "{}: 'T' must hold 3 values", file.string());
  std::vector<double> R16(16, 0.0);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R16[static_cast<std::size_t>(4 * i + j)] = R(i, j);
    R16[static_cast<std::size_t>(4 * i + 3)] = T.at<double>(i);
  }
  R16[15] = 1.0;
  c.T_right_left = isometryFrom16(R16, file, "R/T");
  try {
    c.validate();
  } catch (const Error& e) {
    fail(ErrorCategory::Input, "{}: {}", file.string(), e.what());
  }
  return c;
}

void writeOpenCvCalibration(const fs::path& file, const StereoCalibration& calib) {
  calib.validate();
  cv::FileStorage out(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  out << "image_width" << calib.left.width << "image_height" << calib.left.height;
  cv::Mat M1, M2, R, T;
  cv::eigen2cv(calib.left.K, M1);
  cv::eigen2cv(calib.right.K, M2);
  Eigen::Matrix3d Rm = calib.T_right_left.linear();
  Eigen::Vector3d Tm = calib.T_right_left.translation();
  cv::eigen2cv(Rm, R);
  cv::eigen2cv(Tm, T);
  out << "M1" << M1 << "D1" << cv::Mat(calib.left.distortion, true).reshape(1, 1);
  out << "M2" << M2 << "D2" << cv::Mat(calib.right.distortion, true).reshape(1, 1);
  out << "R" << R << "T" << T;
  const RectifyMats r = rectifyMats(calib);
  out << "R1" << r.R1 << "R2" << r.R2 << "P1" << r.P1 << "P2" << r.P2 << "Q" << r.Q;
  writeTextFileAtomic(file, out.releaseAndGetString());
}

// --- ROS camera_info ---------------------------------------------------------------------------
namespace {
struct RosCamera {
  CameraCalibration camera;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 3, 4> P = Eigen::Matrix<double, 3, 4>::Zero();
};

RosCamera readRosCamera(const fs::path& file) {
  const YAML::Node root = loadYaml(file, "camera_info file");
  RosCamera r;
  r.camera.width = integer(need(root, "image_width", file), file, "image_width");
  r.camera.height = integer(need(root, "image_height", file), file, "image_height");
  r.camera.K = rosMatrix(root, "camera_matrix", 3, 3, file);
  std::string model = "plumb_bob";
  if (root["distortion_model"]) model = root["distortion_model"].as<std::string>();
  if (model != "plumb_bob" && model != "rational_polynomial")
    fail(ErrorCategory::Input, "{}: distortion_model '{}' is not supported (plumb_bob, rational_polynomial)", file.string(), model);
  const Eigen::MatrixXd D = rosMatrix(root, "distortion_coefficients", -1, -1, file);
  for (int i = 0; i < D.size(); ++i) r.camera.distortion.push_back(D(i));
  r.R = rosMatrix(root, "rectification_matrix", 3, 3, file);
  r.P = rosMatrix(root, "projection_matrix", 3, 4, file);
  r.camera.validate(file.string());
  return r;
}

std::string rosCameraYaml(const std::string& name, const CameraCalibration& c, const Eigen::MatrixXd& R, const Eigen::MatrixXd& P) {
  std::string y;
  y += fmt::format("image_width: {}\nimage_height: {}\ncamera_name: {}\n", c.width, c.height, name);
  y += fmt::format("camera_matrix:\n  rows: 3\n  cols: 3\n  data: {}\n", list(Eigen::MatrixXd(c.K)));
  y += fmt::format("distortion_model: {}\n", c.distortion.size() == 8 ? "rational_polynomial" : "plumb_bob");
  std::vector<double> d = c.distortion;
  if (d.empty()) d.assign(5, 0.0);
  y += fmt::format("distortion_coefficients:\n  rows: 1\n  cols: {}\n  data: {}\n", d.size(), list(d));
  y += fmt::format("rectification_matrix:\n  rows: 3\n  cols: 3\n  data: {}\n", list(R));
  y += fmt::format("projection_matrix:\n  rows: 3\n  cols: 4\n  data: {}\n", list(P));
  return y;
}
}  // namespace

StereoCalibration readRosCameraInfo(const fs::path& left_file, const fs::path& right_file) {
  const RosCamera l = readRosCamera(left_file), r = readRosCamera(right_file);
  // Rectified frames: x_rl = R1 x_l, x_rr = R2 x_r, and x_rr = x_rl - B e_x (ROS: Tx = -fx' B).
  const double fx = r.P(0, 0);
  if (!(fx > 0)) fail(ErrorCategory::Input, "{}: projection_matrix has no positive focal length", right_file.string());
  if (std::abs(r.P(1, 3)) > 1e-9 * std::abs(r.P(0, 3)) + 1e-12 || std::abs(r.P(2, 3)) > 1e-12)
    fail(ErrorCategory::Input, "{}: only horizontal stereo is supported (projection_matrix Ty, Tz must be 0)", right_file.string());
  const double B = -r.P(0, 3) / fx;
  if (!(B > 0)) fail(ErrorCategory::Input, "{}: projection_matrix Tx must be negative (right camera), got {}", right_file.string(), r.P(0, 3));
  StereoCalibration c;
  c.left = l.camera;
  c.right = r.camera;
  const Eigen::Matrix3d R = r.R.transpose() * l.R;
  std::vector<double> T16(16, 0.0);
  const Eigen::Vector3d t = -B * r.R.transpose().col(0);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) T16[static_cast<std::size_t>(4 * i + j)] = R(i, j);
    T16[static_cast<std::size_t>(4 * i + 3)] = t(i);
  }
  T16[15] = 1;
  c.T_right_left = isometryFrom16(T16, left_file, "rectification_matrix");
  c.validate();
  return c;
}

void writeRosCameraInfo(const fs::path& left_file, const fs::path& right_file, const StereoCalibration& calib) {
  calib.validate();
  const RectifyMats r = rectifyMats(calib);
  writeTextFileAtomic(left_file, rosCameraYaml("left", calib.left, toEigen(r.R1), toEigen(r.P1)));
  writeTextFileAtomic(right_file, rosCameraYaml("right", calib.right, toEigen(r.R2), toEigen(r.P2)));
}

// --- Kalibr camchain ---------------------------------------------------------------------------
namespace {
CameraCalibration readKalibrCamera(const YAML::Node& node, const fs::path& file, const std::string& name) {
  CameraCalibration c;
  const std::string model = need(node, "camera_model", file, name).as<std::string>();
  if (model != "pinhole") fail(ErrorCategory::Input, "{}: {}.camera_model '{}' is not supported (pinhole)", file.string(), name, model);
  c.K = kFromIntrinsics(numbers(need(node, "intrinsics", file, name), file, name + ".intrinsics", 4));
  const auto res = numbers(need(node, "resolution", file, name), file, name + ".resolution", 2);
  c.width = static_cast<int>(res[0]);
  c.height = static_cast<int>(res[1]);
  const std::string dmodel = node["distortion_model"] ? node["distortion_model"].as<std::string>() : "none";
  if (dmodel == "radtan") {
    c.distortion = numbers(need(node, "distortion_coeffs", file, name), file, name + ".distortion_coeffs", 4);
  } else if (dmodel != "none") {
    fail(ErrorCategory::Input, "{}: {}.distortion_model '{}' is not supported (radtan, none)", file.string(), name, dmodel);
  }
  c.validate(file.string() + ": " + name);
  return c;
}

std::string kalibrCameraYaml(const CameraCalibration& c, const std::string& name) {
  if (c.distortion.size() > 4)
    for (std::size_t i = 4; i < c.distortion.size(); ++i)
      if (c.distortion[i] != 0.0)
        fail(ErrorCategory::Input, "Kalibr radtan stores 4 distortion coefficients; {} has k3.. = {} (non-zero)", name, c.distortion[i]);
  requireZeroSkew(c, "Kalibr camchain");
  std::vector<double> d(c.distortion.begin(), c.distortion.begin() + std::min<std::ptrdiff_t>(4, std::ssize(c.distortion)));
  std::string y;
  y += "  camera_model: pinhole\n";
  y += fmt::format("  intrinsics: {}\n", list(intrinsicsOf(c)));
  if (d.empty()) {
    y += "  distortion_model: none\n  distortion_coeffs: []\n";
  } else {
    d.resize(4, 0.0);
    y += fmt::format("  distortion_model: radtan\n  distortion_coeffs: {}\n", list(d));
  }
  y += fmt::format("  resolution: [{}, {}]\n", c.width, c.height);
  return y;
}
}  // namespace

StereoCalibration readKalibrCamchain(const fs::path& file) {
  const YAML::Node root = loadYaml(file, "Kalibr camchain");
  StereoCalibration c;
  c.left = readKalibrCamera(need(root, "cam0", file), file, "cam0");
  const YAML::Node cam1 = need(root, "cam1", file);
  c.right = readKalibrCamera(cam1, file, "cam1");
  c.T_right_left = isometryFrom16(numbers(need(cam1, "T_cn_cnm1", file, "cam1"), file, "cam1.T_cn_cnm1", 16), file, "cam1.T_cn_cnm1");
  c.validate();
  return c;
}

void writeKalibrCamchain(const fs::path& file, const StereoCalibration& calib) {
  calib.validate();
  std::string y = "cam0:\n" + kalibrCameraYaml(calib.left, "cam0") + "  rostopic: /cam0/image_raw\n";
  y += "cam1:\n  T_cn_cnm1:\n";
  const Eigen::Matrix4d T = calib.T_right_left.matrix();
  for (int r = 0; r < 4; ++r) y += fmt::format("  - [{}, {}, {}, {}]\n", T(r, 0), T(r, 1), T(r, 2), T(r, 3));
  y += kalibrCameraYaml(calib.right, "cam1") + "  rostopic: /cam1/image_raw\n";
  writeTextFileAtomic(file, y);
}

// --- EuRoC sensor.yaml -------------------------------------------------------------------------
namespace {
Eigen::Isometry3d eurocBodyFromSensor(const YAML::Node& root, const fs::path& file) {
  const YAML::Node tbs = need(root, "T_BS", file);
  return isometryFrom16(numbers(need(tbs, "data", file, "T_BS"), file, "T_BS.data", 16), file, "T_BS");
}
}  // namespace

StereoCalibration readEurocCalibration(const fs::path& cam0_file, const fs::path& cam1_file) {
  auto read = [](const fs::path& file, Eigen::Isometry3d& T_B_S) {
    const YAML::Node root = loadYaml(file, "EuRoC sensor.yaml");
    CameraCalibration c;
    const std::string model = need(root, "camera_model", file).as<std::string>();
    if (model != "pinhole") fail(ErrorCategory::Input, "{}: camera_model '{}' is not supported (pinhole)", file.string(), model);
    c.K = kFromIntrinsics(numbers(need(root, "intrinsics", file), file, "intrinsics", 4));
    const auto res = numbers(need(root, "resolution", file), file, "resolution", 2);
    c.width = static_cast<int>(res[0]);
    c.height = static_cast<int>(res[1]);
    const std::string dmodel = need(root, "distortion_model", file).as<std::string>();
    if (dmodel != "radial-tangential")
      fail(ErrorCategory::Input, "{}: distortion_model '{}' is not supported (radial-tangential)", file.string(), dmodel);
    c.distortion = numbers(need(root, "distortion_coefficients", file), file, "distortion_coefficients", 4);
    T_B_S = eurocBodyFromSensor(root, file);
    c.validate(file.string());
    return c;
  };
  Eigen::Isometry3d T_B_c0, T_B_c1;
  StereoCalibration c;
  c.left = read(cam0_file, T_B_c0);
  c.right = read(cam1_file, T_B_c1);
  c.T_right_left = T_B_c1.inverse() * T_B_c0;
  c.validate();
  return c;
}

Eigen::Isometry3d readEurocBodyFromSensor(const fs::path& file) { return eurocBodyFromSensor(loadYaml(file, "EuRoC sensor.yaml"), file); }

// --- dataset.yaml rig block ---------------------------------------------------------------------
std::string datasetRigYaml(const StereoCalibration& calib) {
  calib.validate();
  requireZeroSkew(calib.left, "the rig block");
  requireZeroSkew(calib.right, "the rig block");
  if (calib.isRectified()) {
    // The flat form of docs/formats.md (footfall stereo sequence), read by io::StereoSequence.
    const StereoRig rig = calib.rectifiedRig();
    return fmt::format("rig:\n  width: {}\n  height: {}\n  fx: {}\n  fy: {}\n  cx: {}\n  cy: {}\n  baseline_m: {}\n", rig.left.width,
                       rig.left.height, rig.left.fx, rig.left.fy, rig.left.cx, rig.left.cy, rig.baseline_m);
  }
  auto cam = [](const CameraCalibration& c) {
    return fmt::format("{{resolution: [{}, {}], intrinsics: {}, distortion: {}}}", c.width, c.height, list(intrinsicsOf(c)),
                       list(c.distortion));
  };
  std::string y = "rig:\n";
  y += "  left: " + cam(calib.left) + "\n";
  y += "  right: " + cam(calib.right) + "\n";
  y += "  T_right_left: " + list(Eigen::MatrixXd(calib.T_right_left.matrix())) + "\n";
  return y;
}

StereoCalibration readDatasetRig(const fs::path& file) {
  const YAML::Node root = loadYaml(file, "dataset file");
  const YAML::Node rig = need(root, "rig", file);
  auto number = [&](const YAML::Node& n, const char* key) {
    const YAML::Node v = need(n, key, file, "rig");
    double x = 0;
    try {
      x = v.as<double>();
    } catch (const YAML::Exception&) {
      fail(ErrorCategory::Input, "{}:{}: rig.{} must be a number", file.string(), v.Mark().line + 1, key);
    }
    if (!std::isfinite(x)) fail(ErrorCategory::Input, "{}: rig.{} must be finite", file.string(), key);
    return x;
  };
  auto cam = [&](const YAML::Node& n, const std::string& name) {
    CameraCalibration c;
    const auto res = numbers(need(n, "resolution", file, "rig." + name), file, "rig." + name + ".resolution", 2);
    c.width = static_cast<int>(res[0]);
    c.height = static_cast<int>(res[1]);
    c.K = kFromIntrinsics(numbers(need(n, "intrinsics", file, "rig." + name), file, "rig." + name + ".intrinsics", 4));
    if (n["distortion"]) c.distortion = numbers(n["distortion"], file, "rig." + name + ".distortion");
    c.validate(file.string() + ": rig." + name);
    return c;
  };
  StereoCalibration c;
  if (rig.IsMap() && rig["fx"]) {
    // Flat rectified form (docs/formats.md): width, height, fx, fy, cx, cy, baseline_m.
    c.left.width = static_cast<int>(number(rig, "width"));
    c.left.height = static_cast<int>(number(rig, "height"));
    c.left.K = kFromIntrinsics({number(rig, "fx"), number(rig, "fy"), number(rig, "cx"), number(rig, "cy")});
    const double B = number(rig, "baseline_m");
    if (!(B > 0)) fail(ErrorCategory::Input, "{}: rig.baseline_m must be positive, got {}", file.string(), B);
    c.right = c.left;
    c.T_right_left = Eigen::Isometry3d::Identity();
    c.T_right_left.translation() = Eigen::Vector3d(-B, 0, 0);
  } else {
    c.left = cam(need(rig, "left", file, "rig"), "left");
    c.right = cam(need(rig, "right", file, "rig"), "right");
    c.T_right_left = isometryFrom16(numbers(need(rig, "T_right_left", file, "rig"), file, "rig.T_right_left", 16), file, "rig.T_right_left");
  }
  try {
    c.validate();
  } catch (const Error& e) {
    fail(ErrorCategory::Input, "{}: {}", file.string(), e.what());
  }
  return c;
}

void writeDatasetRig(const fs::path& file, const StereoCalibration& calib) { writeTextFileAtomic(file, datasetRigYaml(calib)); }

// --- dispatch ------------------------------------------------------------------------------------
namespace {
std::pair<fs::path, fs::path> splitPair(const std::string& s) {
  const auto comma = s.find(',');
  if (comma == std::string::npos || s.find(',', comma + 1) != std::string::npos)
    fail(ErrorCategory::Input, "ROS camera_info calibration must be given as 'left.yaml,right.yaml', got '{}'", s);
  return {s.substr(0, comma), s.substr(comma + 1)};
}

CalibrationFormat detect(const std::string& source) {
  if (source.find(',') != std::string::npos) return CalibrationFormat::Ros;
  std::error_code ec;
  if (fs::is_directory(source, ec)) return CalibrationFormat::Euroc;
  const std::string text = readText(source, "calibration file");
  if (text.find("opencv-matrix") != std::string::npos || text.find("<opencv_storage>") != std::string::npos) return CalibrationFormat::OpenCv;
  YAML::Node root;
  try {
    root = YAML::Load(stripOpenCvDirective(text));
  } catch (const YAML::Exception& e) {
    fail(ErrorCategory::Input, "{}:{}: malformed YAML: {}", source, e.mark.line + 1, e.msg);
  }
  if (root.IsMap()) {
    if (root["rig"]) return CalibrationFormat::Dataset;
    if (root["cam0"] && root["cam1"]) return CalibrationFormat::Kalibr;
    if (root["camera_matrix"])
      fail(ErrorCategory::Input, "{}: a ROS camera_info describes one camera; pass 'left.yaml,right.yaml'", source);
    if (root["T_BS"]) fail(ErrorCategory::Input, "{}: a EuRoC sensor.yaml describes one camera; pass the mav0 folder", source);
  }
  fail(ErrorCategory::Input, "{}: unrecognised calibration (expected OpenCV FileStorage, Kalibr camchain or a dataset.yaml rig block)",
       source);
}

fs::path eurocSensor(const fs::path& dir, const char* cam) {
  for (const fs::path& candidate : {dir / cam / "sensor.yaml", dir / "mav0" / cam / "sensor.yaml"}) {
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec)) return candidate;
  }
  fail(ErrorCategory::Input, "'{}' is not a EuRoC folder: {}/sensor.yaml not found", dir.string(), cam);
}
}  // namespace

StereoCalibration readCalibration(const std::string& source, CalibrationFormat format) {
  if (source.empty()) fail(ErrorCategory::Input, "no calibration given");
  if (format == CalibrationFormat::Auto) format = detect(source);
  switch (format) {
    case CalibrationFormat::OpenCv: return readOpenCvCalibration(source);
    case CalibrationFormat::Ros: {
      const auto [l, r] = splitPair(source);
      return readRosCameraInfo(l, r);
    }
    case CalibrationFormat::Kalibr: return readKalibrCamchain(source);
    case CalibrationFormat::Dataset: return readDatasetRig(source);
    case CalibrationFormat::Euroc: return readEurocCalibration(eurocSensor(source, "cam0"), eurocSensor(source, "cam1"));
    case CalibrationFormat::Auto: break;
  }
  fail(ErrorCategory::Internal, "unhandled calibration format");
}

void writeCalibration(const std::string& target, const StereoCalibration& calib, CalibrationFormat format) {
  switch (format) {
    case CalibrationFormat::OpenCv: return writeOpenCvCalibration(target, calib);
    case CalibrationFormat::Ros: {
      const auto [l, r] = splitPair(target);
      return writeRosCameraInfo(l, r, calib);
    }
    case CalibrationFormat::Kalibr: return writeKalibrCamchain(target, calib);
    case CalibrationFormat::Dataset: return writeDatasetRig(target, calib);
    case CalibrationFormat::Euroc:
    case CalibrationFormat::Auto: break;
  }
  fail(ErrorCategory::Input, "calibration can be written as opencv, ros, kalibr or dataset");
}

}  // namespace footfall::stereo
