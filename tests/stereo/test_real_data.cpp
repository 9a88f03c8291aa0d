// Real images from ../shared/data (see each folder's SOURCE.md). Figures are recorded in
// docs/results/stereo.md; the bounds here leave an honest margin above the measured values.

#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "common/test_data.hpp"
#include "footfall/io/stereo_dataset.hpp"
#include "footfall/stereo/calibration.hpp"
#include "footfall/stereo/depth.hpp"
#include "footfall/stereo/evaluation.hpp"
#include "footfall/stereo/matcher.hpp"
#include "footfall/stereo/rectify.hpp"
#include "footfall/stereo/speckle.hpp"

using namespace footfall;
using namespace footfall::stereo;

namespace {

cv::Mat gray(const std::filesystem::path& p) {
  cv::Mat m = cv::imread(p.string(), cv::IMREAD_GRAYSCALE);
  if (m.empty()) ADD_FAILURE() << "cannot read " << p;
  return m;
}

cv::Mat matchFiltered(const StereoConfig& cfg, const cv::Mat& l, const cv::Mat& r) {
  cv::Mat d = makeMatcher(cfg)->compute(l, r);
  if (cfg.speckle_filter) removeSpeckles(d, cfg.speckleMinAreaPx(d.cols, d.rows), cfg.speckle_max_diff_px);
  return d;
}

struct SceneResult {
  DisparityEvaluation ours, opencv_defaults;
};

SceneResult evalMiddlebury(const std::string& scene, bool speckle = true) {
  const auto root = test::dataRoot() / "middlebury-2014-trainingQ";
  const auto dir = root / "MiddEval3" / "trainingQ" / scene, gtdir = root / "MiddEval3GT" / "trainingQ" / scene;
  const auto calib = io::readMiddleburyCalib(dir / "calib.txt");
  const cv::Mat l = gray(dir / "im0.png"), r = gray(dir / "im1.png");
  const cv::Mat gt = io::readPfm(gtdir / "disp0GT.pfm");
  const cv::Mat mask = gray(gtdir / "mask0nocc.png");
  EXPECT_EQ(gt.cols, calib.width);
  EXPECT_EQ(gt.rows, calib.height);
  StereoConfig cfg;
  cfg.num_disparities_px = (calib.ndisp + 15) / 16 * 16;
  cfg.speckle_filter = speckle;
  return {evaluateDisparity(matchFiltered(cfg, l, r), gt, mask),
          evaluateDisparity(makeOpenCvDefaultSgbm(cfg.num_disparities_px)->compute(l, r), gt, mask)};
}

}  // namespace

TEST(RealData, MiddleburyCalibAndPfm) {
  FOOTFALL_REQUIRE_DATA("middlebury-2014-trainingQ");
  const auto root = test::dataRoot() / "middlebury-2014-trainingQ";
  const auto c = io::readMiddleburyCalib(root / "MiddEval3" / "trainingQ" / "Motorcycle" / "calib.txt");
  EXPECT_DOUBLE_EQ(c.cam0(0, 0), 999.421);
  EXPECT_DOUBLE_EQ(c.doffs_px, 32.778);
  EXPECT_DOUBLE_EQ(c.baseline_mm, 193.001);
  EXPECT_EQ(c.width, 741);
  EXPECT_EQ(c.height, 497);
  EXPECT_EQ(c.ndisp, 70);
  const cv::Mat gt = io::readPfm(root / "MiddEval3GT" / "trainingQ" / "Motorcycle" / "disp0GT.pfm");
  ASSERT_EQ(gt.size(), cv::Size(741, 497));
  int known = 0;
  double max_d = 0;
  for (int r = 0; r < gt.rows; ++r)
    for (int x = 0; x < gt.cols; ++x)
      if (std::isfinite(gt.at<float>(r, x))) {
        ++known;
        max_d = std::max<double>(max_d, gt.at<float>(r, x));
      }
  EXPECT_GT(known, gt.rows * gt.cols * 8 / 10);
  EXPECT_LE(max_d, c.ndisp);  // disparities stay within the stated range
  EXPECT_GT(max_d, 0.5 * c.ndisp);
  // PFM round trip.
  const auto dir = test::tempDir("pfm");
  io::writePfm(dir / "d.pfm", gt);
  const cv::Mat back = io::readPfm(dir / "d.pfm");
  EXPECT_EQ(cv::norm(back != gt, cv::NORM_L1) / 255, cv::norm(gt != gt, cv::NORM_L1) / 255);  // inf == inf, NaN-free
}

TEST(RealData, MiddleburySubsetBad2) {
  FOOTFALL_REQUIRE_DATA("middlebury-2014-trainingQ");
  // Three scenes here (all 15 in stereo_slow): measured nonocc bad-2.0 for the default matcher
  // 3.11 / 3.22 / 3.23 %, OpenCV's SGBM defaults 8.64 / 27.23 / 9.22 %.
  for (const std::string scene : {"Motorcycle", "Adirondack", "Teddy"}) {
    SCOPED_TRACE(scene);
    const auto r = evalMiddlebury(scene);
    EXPECT_LT(r.ours.nonocc.bad_2, 4.5);
    EXPECT_LT(r.ours.nonocc.invalid, 16.0);
    EXPECT_LT(r.ours.nonocc.bad_2, r.opencv_defaults.nonocc.bad_2);
  }
}

TEST(RealData, SpeckleFilterRemovesMismatchesOnMiddlebury) {
  FOOTFALL_REQUIRE_DATA("middlebury-2014-trainingQ");
  // Effect of the pre-filter: fewer wrong disparities, paid for in coverage.
  const auto with = evalMiddlebury("Adirondack", true), without = evalMiddlebury("Adirondack", false);
  EXPECT_LT(with.ours.nonocc.bad_2, without.ours.nonocc.bad_2 - 0.3);
  EXPECT_LT(with.ours.nonocc.bad_4, without.ours.nonocc.bad_4);
  EXPECT_GT(with.ours.nonocc.invalid, without.ours.nonocc.invalid);
}

TEST(RealData, AloeBad2) {
  FOOTFALL_REQUIRE_DATA("opencv-samples-stereo");
  const auto dir = test::dataRoot() / "opencv-samples-stereo";
  const cv::Mat l = gray(dir / "aloeL.jpg"), r = gray(dir / "aloeR.jpg");
  // aloeGT.png holds the full-size disparity directly (scale 1, checked: bad-1 3.8% at scale 1,
  // 66% at 2 or 0.5); 0 = unknown.
  cv::Mat gt8 = cv::imread((dir / "aloeGT.png").string(), cv::IMREAD_UNCHANGED), gt;
  ASSERT_EQ(gt8.type(), CV_8UC1);
  gt8.convertTo(gt, CV_32F);
  gt.setTo(std::numeric_limits<float>::quiet_NaN(), gt8 == 0);
  StereoConfig cfg;
  cfg.num_disparities_px = 224;  // GT reaches 211
  const auto ours = evaluateDisparity(matchFiltered(cfg, l, r), gt);
  const auto ref = evaluateDisparity(makeOpenCvDefaultSgbm(cfg.num_disparities_px)->compute(l, r), gt);
  // Measured: bad-2 1.32 % (invalid 30.0 %, mostly the unmatched left border), OpenCV defaults 14.5 %.
  EXPECT_LT(ours.all.bad_2, 2.0);
  EXPECT_LT(ours.all.invalid, 34.0);
  EXPECT_LT(ours.all.bad_2, ref.all.bad_2);
}

TEST(RealData, EurocRectificationAlignsRows) {
  FOOTFALL_REQUIRE_DATA("euroc-V1_01_easy-micro");
  const auto mav0 = test::dataRoot() / "euroc-V1_01_easy-micro" / "mav0";
  const auto frames = io::readEurocStereoFrames(mav0);
  ASSERT_EQ(frames.size(), 95u);
  const Rectifier rect(readCalibration(mav0.string()));
  EXPECT_NEAR(rect.rig().baseline_m, 0.110, 0.001);
  for (const std::size_t i : {std::size_t{0}, std::size_t{47}, std::size_t{94}}) {
    cv::Mat l, r;
    rect.apply(gray(frames[i].left), gray(frames[i].right), l, r);
    const auto raw = measureVerticalOffset(gray(frames[i].left), gray(frames[i].right), 96, 12);
    const auto off = measureVerticalOffset(l, r, 96, 8);
    SCOPED_TRACE(i);
    EXPECT_GT(off.num_matches, 80);
    // Measured 0.11-0.13 px mean |dy| after rectification.
    EXPECT_LT(off.mean_abs_px, 0.5);
    EXPECT_LT(std::abs(off.mean_px), 0.2);
    EXPECT_GT(raw.mean_abs_px, off.mean_abs_px);  // the raw images are off by more
  }
}

TEST(RealData, EurocFloorIsPlanarAndLevelWithGroundTruthGravity) {
  FOOTFALL_REQUIRE_DATA("euroc-V1_01_easy-micro");
  const auto root = test::dataRoot() / "euroc-V1_01_easy-micro";
  const auto frames = io::readEurocStereoFrames(root / "mav0");
  ASSERT_FALSE(frames.empty());
  const auto calib = readCalibration((root / "mav0").string());
  StereoConfig cfg;
  cfg.num_disparities_px = 96;  // the floor below the camera reaches ~70 px
  StereoPipeline pipeline(cfg, calib);
  // Frame 40 has a ground-truth pose (the GT starts at frame 21).
  const auto& fr = frames[40];
  const auto res = pipeline.process(gray(fr.left), gray(fr.right), static_cast<double>(fr.timestamp_ns) * 1e-9);
  const int row0 = res.depth.height() * 65 / 100;  // the lower third of the image sees only floor
  const auto plane = fitDepthPlane(res.depth, cv::Rect(0, row0, res.depth.width(), res.depth.height() - row0));
  // Measured: RMS 6.6 mm with 95 % inliers.
  EXPECT_LT(plane.fit.rms_residual_m, 0.012);
  EXPECT_GT(plane.inlier_fraction, 0.85);

  // The floor normal must agree with gravity from the ground-truth orientation:
  // up in the rectified camera frame = R_rect_left * R_cam_body * R_body_world * e_z.
  std::ifstream gt(root / "groundtruth_openvins" / "V1_01_easy_original.txt");
  std::string line;
  double best_dt = 1e9;
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  while (std::getline(gt, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    double t, x, y, z, qx, qy, qz, qw;
    in >> t >> x >> y >> z >> qx >> qy >> qz >> qw;
    if (const double dt = std::abs(t - res.depth.timestamp_s); dt < best_dt) {
      best_dt = dt;
      q_world_body = Eigen::Quaterniond(qw, qx, qy, qz);
    }
  }
  ASSERT_LT(best_dt, 0.005);
  // T_BS of cam0 (EuRoC sensor.yaml rotation part).
  Eigen::Matrix3d R_body_cam;
  R_body_cam << 0.0148655429818, -0.999880929698, 0.00414029679422, 0.999557249008, 0.0149672133247, 0.025715529948, -0.0257744366974,
      0.00375618835797, 0.999660727178;
  const Eigen::Vector3d up_rect = pipeline.rectifier().R_rect_left() * R_body_cam.transpose() * q_world_body.toRotationMatrix().transpose() *
                                  Eigen::Vector3d::UnitZ();
  const double angle_deg = std::acos(std::min(1.0, std::abs(up_rect.normalized().dot(plane.fit.plane.normal)))) * 180.0 / M_PI;
  EXPECT_LT(angle_deg, 3.0) << "floor normal vs ground-truth gravity";
}
