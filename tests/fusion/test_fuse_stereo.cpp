// `footfall fuse` on the simulator's stereo sequences: outputs and errors against ground truth
// on a tiny recorded walk, and the bad-input cases (missing frame, frame without depth, pose jump
// in the state estimate, unreadable data set) on the same path.

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "common/run_cli.hpp"
#include "common/test_data.hpp"
#include "footfall/core/json.hpp"
#include "footfall/io/heightmap_io.hpp"

namespace footfall {
namespace {

namespace fs = std::filesystem;

// 6 frames of 192x192 at the start of a uniform-blocks walk (the legs in view), recorded once.
const fs::path& recordedSequence() {
  static const fs::path dir = [] {
    const fs::path d = test::tempDir("fuse-stereo-seq");
    fs::remove_all(d);
    const auto r = test::runCli("-q sim render --course uniform-blocks --walk straight --frames 6 --set sim.camera.width_px=192 "
                                "--set sim.camera.height_px=192 --set sim.camera.samples_per_pixel=1 --set sim.camera.shadows=false "
                                "--out \"" + d.string() + "\"");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return d;
  }();
  return dir;
}

fs::path copyOf(const std::string& name) {
  const fs::path d = test::tempDir(name);
  fs::remove_all(d);
  fs::copy(recordedSequence(), d, fs::copy_options::recursive);
  return d;
}

test::CliResult fuse(const fs::path& data, const fs::path& out) {
  // Coarse voxels and heightmap cells keep the test fast; the LIDAR baseline with few beams. At
  // 192 px the stereo depth is 2.7x noisier than at 512 px (7x the variance): a low weight gate;
  // the depth-edge mask and its span scaled down with the image.
  return test::runCli("-q fuse \"" + data.string() + "\" --out \"" + out.string() +
                      "\" --no-mesh --set fusion.voxel_size_m=0.04 --set fusion.truncation_m=0.12 --set fusion.min_observations=2 "
                      "--set fusion.min_weight=0.002 --set fusion.heightmap_resolution_m=0.04 --set stereo.num_disparities_px=32 "
                      "--set fusion.stereo_edge_mask_px=1 --set fusion.stereo_edge_span_px=2 --set sim.lidar.beams_per_line=60 --eval-every 2");
}

TEST(FuseStereo, WritesOutputsAndErrorsAgainstTheCourse) {
  const fs::path data = recordedSequence();
  const fs::path out = test::tempDir("fuse-stereo-out");
  const auto r = fuse(data, out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"heightmap.yaml", "heightmap.png", "course_heightmap.yaml", "trajectory.txt", "metrics.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const Json m = readJsonFile(out / "metrics.json");
  EXPECT_EQ(m["format"].get<std::string>(), "footfall-stereo-sequence");
  EXPECT_EQ(m["frames"].get<int>(), 6);
  EXPECT_EQ(m["frames_missing"].get<int>(), 0);
  EXPECT_GT(m["stereo_valid_fraction"].get<double>(), 0.3);
  // The first pose is the true one; 6 frames of standing / a first step cannot drift far.
  EXPECT_LT(m["ate_rmse_m"].get<double>(), 0.05);
  ASSERT_TRUE(m.contains("prior_ate_rmse_m"));
  // Floor in front of the robot at 4 cm voxels and 192 px stereo after 6 frames (measured: mean
  // 2.8 cm, RMSE 12 cm, coverage 71%); the 512 px accuracy is the slow test's.
  const Json& floor = m["floor_height_error_m"];
  EXPECT_GT(floor["cells"].get<int>(), 500);
  EXPECT_LT(std::abs(floor["mean"].get<double>()), 0.06);
  EXPECT_LT(floor["rmse"].get<double>(), 0.2);
  EXPECT_GT(floor["coverage"].get<double>(), 0.4);
  // Every cell with an error is either one of the visible ones it covers or counted apart.
  const double covered = floor["coverage"].get<double>() * floor["cells_visible"].get<double>();
  EXPECT_NEAR(covered + floor["cells_not_visible"].get<double>(), floor["cells"].get<double>(), 0.5);
  const double hidden_share = floor["not_visible_squared_error_share"].get<double>();
  EXPECT_GE(hidden_share, 0.0);
  EXPECT_LE(hidden_share, 1.0);
  for (const char* k : {"height_error_m", "lidar_height_error_m", "raw_stereo_height_error_m", "legs", "cells_off_2cm"})
    EXPECT_TRUE(m.contains(k)) << k;
  EXPECT_GT(m["lidar_height_error_m"]["cells"].get<int>(), 0);
  const Heightmap map = io::readHeightmap(out / "heightmap.yaml");
  EXPECT_EQ(map.frame, "humanoid");
  EXPECT_GT(map.coverage(), 0.01);
  fs::remove_all(out);
}

TEST(FuseStereo, MissingFrameIsSkippedWithALog) {
  const fs::path data = copyOf("fuse-stereo-missing");
  fs::remove(data / "left" / "000003.png");
  const fs::path out = test::tempDir("fuse-stereo-missing-out");
  const auto r = fuse(data, out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("frame 3 skipped"), std::string::npos) << r.err;
  const Json m = readJsonFile(out / "metrics.json");
  EXPECT_EQ(m["frames"].get<int>(), 5);
  EXPECT_EQ(m["frames_missing"].get<int>(), 1);
  EXPECT_LT(m["ate_rmse_m"].get<double>(), 0.05);
  fs::remove_all(data);
  fs::remove_all(out);
}

// --depth ground-truth fuses the rendered depth: the floor comes out far closer to the course
// than from 192 px stereo. A sequence without depth_gt images is an input error, before any output.
TEST(FuseStereo, RenderedDepthSeparatesFusionFromStereo) {
  const fs::path data = recordedSequence();
  const fs::path out_stereo = test::tempDir("fuse-depth-stereo"), out_gt = test::tempDir("fuse-depth-gt");
  ASSERT_EQ(fuse(data, out_stereo).exit_code, 0);
  const auto r = test::runCli("-q fuse \"" + data.string() + "\" --out \"" + out_gt.string() +
                              "\" --no-mesh --depth ground-truth --set fusion.voxel_size_m=0.04 --set fusion.truncation_m=0.12 "
                              "--set fusion.min_observations=2 --set fusion.min_weight=0.002 --set fusion.heightmap_resolution_m=0.04 "
                              "--set stereo.num_disparities_px=32 --set sim.lidar.beams_per_line=60 --eval-every 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json stereo = readJsonFile(out_stereo / "metrics.json")["floor_height_error_m"];
  const Json exact = readJsonFile(out_gt / "metrics.json")["floor_height_error_m"];
  EXPECT_GT(exact["cells"].get<int>(), 500);
  EXPECT_LT(exact["rmse"].get<double>(), 0.5 * stereo["rmse"].get<double>());
  EXPECT_LT(std::abs(exact["mean"].get<double>()), 0.02);

  const fs::path no_gt = copyOf("fuse-depth-nogt");
  std::string yaml;
  {
    std::ifstream in(no_gt / "dataset.yaml");
    yaml.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto at = yaml.find("depth_gt: depth_gt/%06d.png");
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, std::string("depth_gt: depth_gt/%06d.png").size(), "depth_gt: \"\"");
  std::ofstream(no_gt / "dataset.yaml") << yaml;
  const fs::path out_none = test::tempDir("fuse-depth-nogt-out");
  fs::remove_all(out_none);
  const auto bad = test::runCli("-q fuse \"" + no_gt.string() + "\" --out \"" + out_none.string() + "\" --depth ground-truth");
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("has no depth_gt images"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(out_none)) << "nothing written";
  for (const auto& d : {out_stereo, out_gt, no_gt}) fs::remove_all(d);
}

TEST(FuseStereo, FrameWithoutDepthIsSkipped) {
  // A uniform pair has no texture to match: no valid depth at all.
  const fs::path data = copyOf("fuse-stereo-nodepth");
  const cv::Mat flat(192, 192, CV_8UC1, cv::Scalar(128));
  ASSERT_TRUE(cv::imwrite((data / "left" / "000002.png").string(), flat));
  ASSERT_TRUE(cv::imwrite((data / "right" / "000002.png").string(), flat));
  const fs::path out = test::tempDir("fuse-stereo-nodepth-out");
  const auto r = fuse(data, out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("valid depth pixels"), std::string::npos) << r.err;
  const Json m = readJsonFile(out / "metrics.json");
  EXPECT_EQ(m["frames"].get<int>(), 6);
  EXPECT_EQ(m["frames_skipped"].get<int>(), 1);
  EXPECT_GT(m["floor_height_error_m"]["cells"].get<int>(), 500);
  EXPECT_LT(std::abs(m["floor_height_error_m"]["mean"].get<double>()), 0.06);
  fs::remove_all(data);
  fs::remove_all(out);
}

TEST(FuseStereo, StateEstimateJumpIsNotIntegrated) {
  const fs::path data = copyOf("fuse-stereo-jump");
  // Frame 3 of the state estimate 1 m off: the jump into and out of it is refused.
  std::ifstream in(data / "poses_estimate.txt");
  std::stringstream edited;
  std::string line;
  int frame = 0;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != '#' && frame++ == 3) {
      std::istringstream s(line);
      double v[8];
      for (double& x : v) s >> x;
      v[1] += 1.0;
      line = fmt::format("{:.6f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f}", v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]);
    }
    edited << line << "\n";
  }
  in.close();
  std::ofstream(data / "poses_estimate.txt") << edited.str();
  const fs::path out = test::tempDir("fuse-stereo-jump-out");
  const auto r = fuse(data, out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("jumps"), std::string::npos) << r.err;
  const Json m = readJsonFile(out / "metrics.json");
  EXPECT_GE(m["frames_skipped"].get<int>(), 1);
  EXPECT_LT(m["ate_rmse_m"].get<double>(), 0.05);  // the camera did not follow the jump
  EXPECT_GT(m["floor_height_error_m"]["cells"].get<int>(), 500);
  EXPECT_LT(std::abs(m["floor_height_error_m"]["mean"].get<double>()), 0.06);
  fs::remove_all(data);
  fs::remove_all(out);
}

TEST(FuseStereo, UnreadableSequenceIsAnInputError) {
  const fs::path data = copyOf("fuse-stereo-bad");
  const fs::path out = test::tempDir("fuse-stereo-bad-out");
  std::ofstream(data / "poses_gt.txt", std::ios::app) << "9.9 0 0 0 0 0 0 1\n";
  auto r = fuse(data, out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("7 poses for 6 frames"), std::string::npos) << r.err;
  std::ofstream(data / "dataset.yaml") << "footfall_stereo_sequence: [1\n";
  r = fuse(data, out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("dataset.yaml"), std::string::npos) << r.err;
  fs::remove_all(data);
  fs::remove_all(out);
}

}  // namespace
}  // namespace footfall
