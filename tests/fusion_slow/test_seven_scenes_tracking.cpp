// Acceptance on real data (issue: tracking on 7scenes-redkitchen): visual tracking from depth
// alone over all 800 Kinect frames against the given poses, and consistency of the fused surface
// with each frame's depth. Figures recorded in docs/results/fusion.md.

#include <filesystem>

#include <gtest/gtest.h>

#include "common/run_cli.hpp"
#include "common/test_data.hpp"
#include "footfall/core/json.hpp"
#include "footfall/footfall_config.hpp"

namespace footfall {
namespace {

TEST(SevenScenesTracking, VisualTrackingFollowsTheGivenPoses) {
  FOOTFALL_REQUIRE_DATA("7scenes-redkitchen");
  const auto out = test::tempDir("fuse-7scenes");
  const std::string data = (test::dataRoot() / "7scenes-redkitchen").string();
  const std::string config = (configDirectory() / "datasets" / "7scenes.yaml").string();
  const auto r = test::runCli("-q fuse \"" + data + "\" --out \"" + out.string() + "\" --no-mesh --config \"" + config + "\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json m = readJsonFile(out / "metrics.json");
  std::cerr << "7-Scenes: ATE RMSE " << m["ate_rmse_m"] << " m (aligned " << m["ate_aligned_rmse_m"] << " m), surface distance "
            << m["surface_distance_m"].dump() << "\n";
  EXPECT_EQ(m["frames"].get<int>(), 800);
  EXPECT_GE(m["frames_tracked"].get<int>(), 790);
  // Issue target: 5 cm ATE RMSE, the TUM benchmark's definition (after a rigid alignment of the
  // whole trajectory): measured 4.60 cm, 7.80 cm with only the first pose shared
  // (docs/results/fusion.md).
  EXPECT_LT(m["ate_aligned_rmse_m"].get<double>(), 0.05);
  EXPECT_LT(m["ate_rmse_m"].get<double>(), 0.09);
  EXPECT_LT(m["surface_distance_m"]["mean"].get<double>(), 0.012);
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace footfall
