// Fusion of real stereo: the EuRoC V1_01_easy micro slice (raw VI-Sensor pairs, rectified from
// the data set's calibration, matched, fused with visual tracking). The MAV is held still above the
// Vicon room's floor for the whole slice, so the checks are a gravity-aligned, level floor at
// the ground truth's floor height and a trajectory that stays put. Figures in
// docs/results/fusion.md.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include <gtest/gtest.h>

#include "common/run_cli.hpp"
#include "common/test_data.hpp"
#include "footfall/core/json.hpp"
#include "footfall/footfall_config.hpp"
#include "footfall/io/heightmap_io.hpp"

namespace footfall {
namespace {

TEST(EurocFusion, TheFloorComesOutLevelAndTheTrajectoryStill) {
  FOOTFALL_REQUIRE_DATA("euroc-V1_01_easy-micro");
  const auto out = test::tempDir("fuse-euroc");
  const auto root = test::dataRoot() / "euroc-V1_01_easy-micro";
  const std::string config = (configDirectory() / "datasets" / "euroc.yaml").string();
  const auto r = test::runCli("-q fuse \"" + root.string() + "\" --out \"" + out.string() + "\" --no-mesh --config \"" + config +
                              "\" --ground-truth \"" + (root / "groundtruth_openvins" / "V1_01_easy_original.txt").string() + "\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json m = readJsonFile(out / "metrics.json");
  // The ground truth starts at frame 21 of the 95: 74 frames fused from there.
  EXPECT_EQ(m["first_frame"].get<int>(), 21);
  EXPECT_EQ(m["frames"].get<int>(), 74);
  EXPECT_GE(m["frames_tracked"].get<int>(), 70);
  EXPECT_GT(m["valid_depth_fraction"].get<double>(), 0.5);
  // Measured 3.6 mm (the ground truth itself moves less than 3 mm over the slice).
  EXPECT_LT(m["ate_rmse_m"].get<double>(), 0.01);

  // Floor: the most common height, and a plane through the cells near it (measured: z = 0.014 m,
  // 1.3 deg from level, 51% of the known cells within 3 cm; the rest are mattresses and walls).
  const Heightmap map = io::readHeightmap(out / "heightmap.yaml");
  std::vector<double> heights;
  for (int row = 0; row < map.geometry.rows; ++row)
    for (int col = 0; col < map.geometry.cols; ++col)
      if (map.known(row, col)) heights.push_back(map.height(row, col));
  ASSERT_GT(heights.size(), 38000u);  // 45,657 known cells (33,891 with the default shadow gate: stripes)
  std::nth_element(heights.begin(), heights.begin() + heights.size() / 2, heights.end());
  const double floor_z = heights[heights.size() / 2];
  EXPECT_NEAR(floor_z, 0.0, 0.05);
  Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
  Eigen::Vector3d Atb = Eigen::Vector3d::Zero();
  int near_floor = 0;
  for (int row = 0; row < map.geometry.rows; ++row)
    for (int col = 0; col < map.geometry.cols; ++col) {
      if (!map.known(row, col) || std::abs(map.height(row, col) - floor_z) > 0.03) continue;
      const Eigen::Vector2d xy = map.geometry.cellCenter(row, col);
      const Eigen::Vector3d a(xy.x(), xy.y(), 1.0);
      AtA += a * a.transpose();
      Atb += a * map.height(row, col);
      ++near_floor;
    }
  EXPECT_GT(near_floor, 0.35 * static_cast<double>(heights.size()));
  const Eigen::Vector3d plane = AtA.ldlt().solve(Atb);  // z = a x + b y + c
  EXPECT_LT(std::atan(std::hypot(plane.x(), plane.y())) * 180.0 / M_PI, 3.0);
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace footfall
