#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "common/run_cli.hpp"
#include "common/test_data.hpp"
#include "footfall/core/error.hpp"
#include "footfall/core/json.hpp"
#include "footfall/io/heightmap_io.hpp"
#include "footfall/io/seven_scenes.hpp"

namespace footfall {
namespace {

const char* kSevenScenes = "7scenes-redkitchen";

TEST(SevenScenes, ReadsDepthPoseAndIntrinsics) {
  FOOTFALL_REQUIRE_DATA(kSevenScenes);
  const auto seq = io::openSevenScenes(test::dataRoot() / kSevenScenes);
  EXPECT_EQ(seq.frame_ids.size(), 800u);
  EXPECT_EQ(seq.camera.width, 640);
  EXPECT_DOUBLE_EQ(seq.camera.fx, 585.0);
  const auto f = io::readSevenScenesFrame(seq, 0, true);
  ASSERT_EQ(f.depth_m.type(), CV_32F);
  int valid = 0;
  for (int v = 0; v < f.depth_m.rows; ++v)
    for (int u = 0; u < f.depth_m.cols; ++u) {
      const float d = f.depth_m.at<float>(v, u);
      if (d == d) {
        ++valid;
        EXPECT_GE(d, 0.8f);
        EXPECT_LE(d, 3.7f);
      }
    }
  EXPECT_GT(valid, 0.8 * 640 * 480);
  EXPECT_TRUE(f.has_pose);
  EXPECT_NEAR(f.T_world_camera.translation().x(), -0.3404563, 1e-6);
  EXPECT_FALSE(f.intensity.empty());
  const cv::Mat sigma = io::kinectDepthSigma(f.depth_m);
  EXPECT_NEAR(sigma.at<float>(240, 320), 0.0012 + 0.0019 * std::pow(f.depth_m.at<float>(240, 320) - 0.4, 2), 1e-6);
}

TEST(SevenScenes, BadFoldersAreInputErrors) {
  EXPECT_THROW(io::openSevenScenes("/nonexistent/7scenes"), Error);
  const auto dir = test::tempDir("seven-empty");
  EXPECT_THROW(io::openSevenScenes(dir), Error);
  // A corrupt depth file is named in the error.
  std::ofstream(dir / "frame-000000.depth.png") << "not a png";
  const auto seq = io::openSevenScenes(dir);
  try {
    io::readSevenScenesFrame(seq, 0);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::Input);
    EXPECT_NE(std::string(e.what()).find("frame-000000.depth.png"), std::string::npos);
  }
  std::filesystem::remove_all(dir);
}

TEST(FuseCli, WritesAllOutputsForASevenScenesSlice) {
  FOOTFALL_REQUIRE_DATA(kSevenScenes);
  const auto out = test::tempDir("fuse-cli");
  const std::string data = (test::dataRoot() / kSevenScenes).string();
  const auto r = test::runCli("-q fuse \"" + data + "\" --out \"" + out.string() +
                              "\" --frames 6 --stride 4 --consistency-every 3 --set fusion.voxel_size_m=0.04 "
                              "--set fusion.truncation_m=0.12 --set fusion.volume_size_m=[4,4,4] --set fusion.min_observations=2 "
                              "--set fusion.window_height_offset_m=0 --set fusion.tracking.mode=visual");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"heightmap.yaml", "heightmap.png", "mesh.ply", "trajectory.txt", "metrics.json"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  const Json m = readJsonFile(out / "metrics.json");
  EXPECT_EQ(m["frames"].get<int>(), 6);
  ASSERT_TRUE(m.contains("ate_rmse_m"));
  EXPECT_LT(m["ate_rmse_m"].get<double>(), 0.1);
  EXPECT_GT(m["surface_distance_m"]["count"].get<int>(), 1000);
  EXPECT_LT(m["surface_distance_m"]["mean"].get<double>(), 0.03);
  EXPECT_TRUE(m["stage_ms"].contains("integrate"));
  const Heightmap map = io::readHeightmap(out / "heightmap.yaml");
  // Six frames of a kitchen fill a small part of the 4 x 4 m window (measured 0.64%).
  EXPECT_GT(map.coverage(), 0.004);
  EXPECT_EQ(test::countLines(r.out), 1);
  std::filesystem::remove_all(out);
}

TEST(FuseCli, UnreadableDataSetIsAnInputError) {
  const auto out = test::tempDir("fuse-bad");
  auto r = test::runCli("fuse /nonexistent/dataset --out \"" + out.string() + "\"");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("does not exist"), std::string::npos);
  r = test::runCli("fuse \"" + out.string() + "\" --out \"" + (out / "o").string() + "\"");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not a data set"), std::string::npos);
  std::filesystem::remove_all(out);
}

TEST(FuseCli, BadEurocFoldersAreInputErrors) {
  const auto dir = test::tempDir("fuse-euroc-bad");
  const auto out = (dir / "out").string();
  // cam0 listed, cam1 missing: not a EuRoC layout.
  std::filesystem::create_directories(dir / "a" / "mav0" / "cam0" / "data");
  std::ofstream(dir / "a" / "mav0" / "cam0" / "data.csv") << "#timestamp [ns],filename\n1403715273262142976,1403715273262142976.png\n";
  auto r = test::runCli("fuse \"" + (dir / "a").string() + "\" --out \"" + out + "\"");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("is not a EuRoC mav0 folder"), std::string::npos) << r.err;
  // Both cameras listed, no image shipped: no stereo pairs.
  std::filesystem::create_directories(dir / "a" / "mav0" / "cam1" / "data");
  std::filesystem::copy_file(dir / "a" / "mav0" / "cam0" / "data.csv", dir / "a" / "mav0" / "cam1" / "data.csv");
  r = test::runCli("fuse \"" + (dir / "a").string() + "\" --out \"" + out + "\"");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("has no stereo pairs"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "metrics.json"));
  std::filesystem::remove_all(dir);
}

TEST(FuseCli, EurocGroundTruthThatMissesEveryFrameIsAnInputError) {
  FOOTFALL_REQUIRE_DATA("euroc-V1_01_easy-micro");
  const auto dir = test::tempDir("fuse-euroc-gt");
  std::ofstream(dir / "gt.txt") << "1000.0 0 0 0 0 0 0 1\n1000.1 0 0 0 0 0 0 1\n";  // years before the recording
  const auto r = test::runCli("fuse \"" + (test::dataRoot() / "euroc-V1_01_easy-micro").string() + "\" --out \"" + (dir / "out").string() +
                              "\" --ground-truth \"" + (dir / "gt.txt").string() + "\"");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no pose within 5 ms"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "metrics.json"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace footfall
