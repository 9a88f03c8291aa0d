#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/run_cli.hpp"
#include "common/test_data.hpp"
#include "footfall/stereo/benchmark.hpp"
#include "footfall/stereo/calibration.hpp"
#include "footfall/stereo/depth.hpp"

using namespace footfall;

namespace {
struct Fixture {
  std::filesystem::path dir;
  stereo::SyntheticPair pair;
  StereoRig rig;
};

Fixture writeSyntheticInputs(const std::string& name) {
  Fixture f{test::tempDir(name), stereo::makeSyntheticPair(320, 240, 63, 9), {}};
  f.rig.left = PinholeCamera::fromFov(320, 240, 1.4, 1.1);
  f.rig.baseline_m = 0.3;  // depths 1-6 m for the synthetic disparities
  cv::imwrite((f.dir / "left.png").string(), f.pair.left);
  cv::imwrite((f.dir / "right.png").string(), f.pair.right);
  stereo::writeDatasetRig(f.dir / "rig.yaml", stereo::StereoCalibration::fromRig(f.rig));
  return f;
}
}  // namespace

TEST(StereoCli, MatchWritesDisparityDepthAndColour) {
  const Fixture f = writeSyntheticInputs("cli-match");
  const auto out = f.dir / "out";
  const auto r = test::runCli("stereo match --left " + (f.dir / "left.png").string() + " --right " + (f.dir / "right.png").string() +
                              " --calib " + (f.dir / "rig.yaml").string() + " --out " + out.string() + " --set stereo.max_depth_m=20");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("already rectified"), std::string::npos);
  const cv::Mat disp = cv::imread((out / "disparity.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat depth = cv::imread((out / "depth.tiff").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat color = cv::imread((out / "disparity_color.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(disp.type(), CV_16UC1);
  ASSERT_EQ(depth.type(), CV_32FC1);
  ASSERT_EQ(color.type(), CV_8UC3);
  // value = 16 d, and depth = f B / d where valid.
  int checked = 0;
  for (int y = 10; y < 240; y += 20)
    for (int x = 100; x < 320; x += 20) {
      const std::uint16_t v = disp.at<std::uint16_t>(y, x);
      if (v == 0) continue;
      EXPECT_NEAR(v / 16.0, f.pair.disparity.at<float>(y, x), 1.0);
      // The PNG holds d to 1/16 px; the depth comes from the unrounded (sub-pixel refined) d.
      const double z = f.rig.left.fx * f.rig.baseline_m / (v / 16.0);
      EXPECT_NEAR(depth.at<float>(y, x), z, z * z / (f.rig.left.fx * f.rig.baseline_m) / 32.0 + 1e-4);
      ++checked;
    }
  EXPECT_GT(checked, 80);
}

TEST(StereoCli, BadInputIsExitTwoWithAClearMessage) {
  const Fixture f = writeSyntheticInputs("cli-bad");
  const std::string L = (f.dir / "left.png").string(), R = (f.dir / "right.png").string(), C = (f.dir / "rig.yaml").string();
  cv::Mat smaller;
  cv::resize(f.pair.right, smaller, cv::Size(300, 240));
  cv::imwrite((f.dir / "small.png").string(), smaller);
  std::ofstream(f.dir / "junk.png") << "not an image";
  auto expectError = [&](const std::string& args, const std::string& needle) {
    const auto r = test::runCli(args + " --out " + (f.dir / "o").string());
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  };
  expectError("stereo match --left " + L + " --right " + (f.dir / "small.png").string() + " --calib " + C, "right image is 300 x 240");
  expectError("stereo match --left " + L + " --right " + (f.dir / "junk.png").string() + " --calib " + C, "not a readable image");
  expectError("stereo match --left " + L + " --right " + (f.dir / "missing.png").string() + " --calib " + C, "does not exist");
  StereoRig other = f.rig;
  other.left = PinholeCamera::fromFov(640, 480, 1.4, 1.1);
  stereo::writeDatasetRig(f.dir / "other.yaml", stereo::StereoCalibration::fromRig(other));
  expectError("stereo match --left " + L + " --right " + R + " --calib " + (f.dir / "other.yaml").string(), "calibration is for 640 x 480");
  expectError("stereo match --left " + L + " --right " + R + " --calib " + C + " --set stereo.num_disparities_px=320", "impossible");
  expectError("stereo match --left " + L + " --right " + R + " --calib " + C + " --set stereo.num_disparities_px=50", "multiple of 16");
}

TEST(StereoCli, EvalWritesMiddleburyJson) {
  const Fixture f = writeSyntheticInputs("cli-eval");
  cv::Mat gt16;
  f.pair.disparity.convertTo(gt16, CV_16U, 4.0);  // 8/16-bit GT stored scaled, here x4
  cv::imwrite((f.dir / "gt.png").string(), gt16);
  const auto json = f.dir / "eval.json";
  const auto r = test::runCli("stereo eval --left " + (f.dir / "left.png").string() + " --right " + (f.dir / "right.png").string() +
                              " --gt " + (f.dir / "gt.png").string() + " --gt-scale 4 --ndisp 64 --compare-opencv-defaults --json " +
                              json.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json j = readJsonFile(json);
  for (const char* region : {"all", "nonocc"})
    for (const char* key : {"bad_0_5", "bad_1", "bad_2", "bad_4", "invalid", "total_bad_2", "avg_err", "rms_err"}) {
      ASSERT_TRUE(j[region].contains(key)) << region << "." << key;
      EXPECT_GE(j[region][key].get<double>(), 0.0);
    }
  // The left 64 columns cannot be matched; elsewhere the synthetic pair is easy.
  EXPECT_LT(j["all"]["bad_2"].get<double>(), 1.0);
  EXPECT_LT(j["all"]["invalid"].get<double>(), 100.0 * 70 / 320);
  EXPECT_TRUE(j.contains("opencv_defaults"));
}
