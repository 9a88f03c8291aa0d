#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "common/test_data.hpp"
#include "footfall/core/error.hpp"
#include "footfall/stereo/calibration.hpp"
#include "footfall/stereo/rectify.hpp"

using namespace footfall;
using namespace footfall::stereo;

namespace {

/// A distorted, slightly converged pair like a real head (EuRoC-like numbers).
StereoCalibration sampleCalibration() {
  StereoCalibration c;
  c.left.width = c.right.width = 752;
  c.left.height = c.right.height = 480;
  c.left.K << 458.654, 0, 367.215, 0, 457.296, 248.375, 0, 0, 1;
  c.right.K << 457.587, 0, 379.999, 0, 456.134, 255.238, 0, 0, 1;
  c.left.distortion = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
  c.right.distortion = {-0.28368365, 0.07451284, -0.00010473, -3.55590700e-05};
  c.T_right_left = Eigen::Isometry3d::Identity();
  c.T_right_left.linear() = (Eigen::AngleAxisd(0.004, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(-0.002, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(0.001, Eigen::Vector3d::UnitZ()))
                                .toRotationMatrix();
  c.T_right_left.translation() = Eigen::Vector3d(-0.110, 0.0004, -0.0008);
  return c;
}

void expectSame(const StereoCalibration& a, const StereoCalibration& b, double tol) {
  EXPECT_EQ(a.left.width, b.left.width);
  EXPECT_EQ(a.left.height, b.left.height);
  EXPECT_LT((a.left.K - b.left.K).cwiseAbs().maxCoeff(), tol);
  EXPECT_LT((a.right.K - b.right.K).cwiseAbs().maxCoeff(), tol);
  ASSERT_GE(b.left.distortion.size(), a.left.distortion.size());
  for (std::size_t i = 0; i < b.left.distortion.size(); ++i) {
    const double expect = i < a.left.distortion.size() ? a.left.distortion[i] : 0.0;
    EXPECT_NEAR(b.left.distortion[i], expect, tol) << i;
  }
  for (std::size_t i = 0; i < b.right.distortion.size(); ++i) {
    const double expect = i < a.right.distortion.size() ? a.right.distortion[i] : 0.0;
    EXPECT_NEAR(b.right.distortion[i], expect, tol) << i;
  }
  EXPECT_LT((a.T_right_left.matrix() - b.T_right_left.matrix()).cwiseAbs().maxCoeff(), tol);
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(Calibration, OpenCvRoundTrip) {
  const auto dir = test::tempDir("calib-cv");
  const auto c = sampleCalibration();
  writeOpenCvCalibration(dir / "calib.yaml", c);
  EXPECT_NE(slurp(dir / "calib.yaml").find("opencv-matrix"), std::string::npos);
  expectSame(c, readOpenCvCalibration(dir / "calib.yaml"), 1e-12);
  expectSame(c, readCalibration((dir / "calib.yaml").string()), 1e-12);  // detected
}

TEST(Calibration, RosCameraInfoRoundTrip) {
  const auto dir = test::tempDir("calib-ros");
  const auto c = sampleCalibration();
  writeRosCameraInfo(dir / "left.yaml", dir / "right.yaml", c);
  const std::string text = slurp(dir / "right.yaml");
  EXPECT_NE(text.find("projection_matrix"), std::string::npos);
  EXPECT_NE(text.find("distortion_model: plumb_bob"), std::string::npos);
  // The extrinsics go through the rectification (R1, R2, P2's Tx) and come back.
  expectSame(c, readCalibration((dir / "left.yaml").string() + "," + (dir / "right.yaml").string()), 1e-9);
}

TEST(Calibration, KalibrCamchainRoundTrip) {
  const auto dir = test::tempDir("calib-kalibr");
  const auto c = sampleCalibration();
  writeKalibrCamchain(dir / "camchain.yaml", c);
  EXPECT_NE(slurp(dir / "camchain.yaml").find("T_cn_cnm1"), std::string::npos);
  expectSame(c, readCalibration((dir / "camchain.yaml").string()), 1e-12);
  // Kalibr's radtan has no k3: refuse rather than silently dropping it.
  auto k3 = c;
  k3.left.distortion.push_back(0.01);
  EXPECT_THROW(writeKalibrCamchain(dir / "k3.yaml", k3), Error);
}

TEST(Calibration, KalibrReadsRealLayout) {
  const auto dir = test::tempDir("calib-kalibr-real");
  std::ofstream(dir / "camchain.yaml") << R"(cam0:
  cam_overlaps: [1]
  camera_model: pinhole
  distortion_coeffs: [-0.28, 0.07, 0.0002, 0.00002]
  distortion_model: radtan
  intrinsics: [458.6, 457.3, 367.2, 248.4]
  resolution: [752, 480]
  rostopic: /cam0/image_raw
cam1:
  T_cn_cnm1:
  - [0.99999, -0.00231, -0.00343, -0.11007]
  - [0.00231, 0.99999, 0.00001, 0.00039]
  - [0.00343, -0.00002, 0.99999, -0.00085]
  - [0.0, 0.0, 0.0, 1.0]
  cam_overlaps: [0]
  camera_model: pinhole
  distortion_coeffs: [-0.28, 0.07, -0.0001, -0.00004]
  distortion_model: radtan
  intrinsics: [457.6, 456.1, 380.0, 255.2]
  resolution: [752, 480]
  rostopic: /cam1/image_raw
)";
  const auto c = readCalibration((dir / "camchain.yaml").string());
  EXPECT_NEAR(c.baselineM(), 0.11008, 1e-4);
  EXPECT_DOUBLE_EQ(c.right.K(0, 2), 380.0);
  EXPECT_EQ(c.left.distortion.size(), 4u);
}

TEST(Calibration, DatasetRigRoundTripAndShortForm) {
  const auto dir = test::tempDir("calib-rig");
  const auto c = sampleCalibration();
  writeDatasetRig(dir / "dataset.yaml", c);
  expectSame(c, readCalibration((dir / "dataset.yaml").string()), 1e-12);

  // A rectified rig in the short form, inside a dataset.yaml that has other keys too.
  std::ofstream(dir / "sim.yaml") << "footfall_stereo_sequence: 1\nframes: 10\nrig:\n  width: 512\n  height: 512\n  fx: 305.1\n"
                                     "  fy: 305.1\n  cx: 255.5\n  cy: 255.5\n  baseline_m: 0.07\nleft: left/%06d.png\n";
  const auto r = readCalibration((dir / "sim.yaml").string());
  ASSERT_TRUE(r.isRectified());
  const StereoRig rig = r.rectifiedRig();
  EXPECT_DOUBLE_EQ(rig.baseline_m, 0.07);
  EXPECT_DOUBLE_EQ(rig.left.fx, 305.1);
  // ... and its round trip, written in the same flat form.
  writeDatasetRig(dir / "rect.yaml", r);
  EXPECT_NE(slurp(dir / "rect.yaml").find("baseline_m: 0.07"), std::string::npos);
  expectSame(r, readDatasetRig(dir / "rect.yaml"), 1e-12);
}

TEST(Calibration, EurocSensorYaml) {
  FOOTFALL_REQUIRE_DATA("euroc-V1_01_easy-micro");
  const auto c = readCalibration((test::dataRoot() / "euroc-V1_01_easy-micro" / "mav0").string());
  EXPECT_DOUBLE_EQ(c.left.K(0, 0), 458.654);
  EXPECT_DOUBLE_EQ(c.right.K(0, 0), 457.587);
  EXPECT_NEAR(c.baselineM(), 0.110, 0.001);  // SOURCE.md: about 0.110 m
  EXPECT_LT(c.T_right_left.translation().x(), 0.0);  // right camera on the left camera's +x side
  EXPECT_FALSE(c.isRectified());
}

TEST(Calibration, ErrorsNameTheProblem) {
  const auto dir = test::tempDir("calib-bad");
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const Error& e) {
      EXPECT_EQ(e.category(), ErrorCategory::Input);
      return std::string(e.what());
    }
    ADD_FAILURE() << "no error";
    return std::string();
  };
  EXPECT_NE(message([&] { readCalibration((dir / "missing.yaml").string()); }).find("does not exist"), std::string::npos);
  std::ofstream(dir / "bad.yaml") << "cam0: [unclosed\n";
  EXPECT_NE(message([&] { readCalibration((dir / "bad.yaml").string()); }).find("malformed YAML"), std::string::npos);
  std::ofstream(dir / "nocam1.yaml") << "cam0: {camera_model: pinhole}\nrig_other: 1\n";
  EXPECT_NE(message([&] { readCalibration((dir / "nocam1.yaml").string()); }).find("unrecognised"), std::string::npos);
  std::ofstream(dir / "ros.yaml") << "image_width: 640\nimage_height: 480\ncamera_matrix: {rows: 3, cols: 3, data: [1,0,0,0,1,0,0,0,1]}\n";
  EXPECT_NE(message([&] { readCalibration((dir / "ros.yaml").string()); }).find("left.yaml,right.yaml"), std::string::npos);
  std::ofstream(dir / "kal.yaml") << "cam0: {camera_model: pinhole, intrinsics: [1, 1, 0], resolution: [10, 10]}\ncam1: {}\n";
  EXPECT_NE(message([&] { readCalibration((dir / "kal.yaml").string()); }).find("cam0.intrinsics"), std::string::npos);
  std::ofstream(dir / "rig.yaml") << "rig: {width: 64, height: 48, fx: 50, fy: 50, cx: 32, cy: 24, baseline_m: -0.1}\n";
  EXPECT_NE(message([&] { readCalibration((dir / "rig.yaml").string()); }).find("baseline_m"), std::string::npos);
}

TEST(Rectification, SyntheticPairRowsAlign) {
  // Project random 3D points through the distorted, converged calibration; after rectifying
  // the pixel coordinates, each point must land on the same row in both images.
  const auto c = sampleCalibration();
  const Rectifier rect(c);
  EXPECT_FALSE(rect.isIdentity());
  EXPECT_NEAR(rect.rig().baseline_m, c.baselineM(), 1e-9);
  std::srand(3);
  int n = 0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p_left(-1.0 + 2.0 * std::rand() / RAND_MAX, -0.6 + 1.2 * std::rand() / RAND_MAX, 1.5 + 3.0 * std::rand() / RAND_MAX);
    const Eigen::Vector3d p_right = c.T_right_left * p_left;
    auto project = [](const CameraCalibration& cam, const Eigen::Vector3d& p) {
      const double x = p.x() / p.z(), y = p.y() / p.z(), r2 = x * x + y * y;
      const auto& d = cam.distortion;
      const double radial = 1 + d[0] * r2 + d[1] * r2 * r2;
      const double xd = x * radial + 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x);
      const double yd = y * radial + d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y;
      return Eigen::Vector2d(cam.K(0, 0) * xd + cam.K(0, 2), cam.K(1, 1) * yd + cam.K(1, 2));
    };
    const Eigen::Vector2d ul = project(c.left, p_left), ur = project(c.right, p_right);
    if (ul.x() < 0 || ul.x() > 751 || ul.y() < 0 || ul.y() > 479 || ur.x() < 0 || ur.x() > 751 || ur.y() < 0 || ur.y() > 479) continue;
    const Eigen::Vector2d rl = rect.rectifyLeftPixel(ul), rr = rect.rectifyRightPixel(ur);
    EXPECT_NEAR(rl.y(), rr.y(), 0.01);
    // Disparity gives back the depth in the rectified frame.
    const double z_rect = (rect.R_rect_left() * p_left).z();
    EXPECT_NEAR(rect.rig().depthFromDisparity(rl.x() - rr.x()), z_rect, 1e-3 * z_rect);
    ++n;
  }
  EXPECT_GT(n, 50);
}

TEST(Rectification, IdentityForRectifiedRigAndSizeChecks) {
  StereoRig rig;
  rig.left = PinholeCamera::fromFov(64, 48, 1.2, 1.0);
  rig.baseline_m = 0.07;
  const Rectifier rect(StereoCalibration::fromRig(rig));
  EXPECT_TRUE(rect.isIdentity());
  EXPECT_DOUBLE_EQ(rect.rig().baseline_m, 0.07);
  cv::Mat l(48, 64, CV_8U, cv::Scalar(1)), r(48, 64, CV_8U, cv::Scalar(2)), lo, ro;
  rect.apply(l, r, lo, ro);
  EXPECT_EQ(lo.at<std::uint8_t>(0, 0), 1);
  cv::Mat wrong(40, 64, CV_8U);
  EXPECT_THROW(rect.apply(wrong, wrong, lo, ro), Error);  // calibration does not match the images
  EXPECT_THROW(rect.apply(l, wrong, lo, ro), Error);      // left/right size mismatch
}
