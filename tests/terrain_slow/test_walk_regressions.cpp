// Closed-loop regressions of the segmentation: `footfall walk` on the uneven-gaps course with
// ground-truth perception. Seed 1 fell at 6.27 m when the regions let the foot end at the edge
// of a tilted block next to a higher one: the state estimate drifts by about a centimetre per
// step between the map a plan was made on and the step's execution, and the displaced contact
// patch then rested on the higher neighbour. Regions now keep a margin from terrain rising above
// their plane (terrain.step_up_margin_m).

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/run_cli.hpp"

namespace footfall::test {
namespace {

nlohmann::json walk(const std::string& extra, const std::filesystem::path& out) {
  const CliResult r = runCli("walk --course uneven-gaps --perception gt --out \"" + out.string() + "\" " + extra);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(out / "metrics.json");
  EXPECT_TRUE(in.good()) << "no metrics.json in " << out;
  nlohmann::json m;
  if (in.good()) in >> m;
  return m;
}

TEST(WalkRegressions, UnevenGapsGroundTruthCompletesWithoutUnsafeSteps) {
  const auto dir = std::filesystem::temp_directory_path() / ("footfall-terrain-walk-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  for (int seed : {1, 2}) {
    SCOPED_TRACE(seed);
    const nlohmann::json m = walk("--seed " + std::to_string(seed), dir / std::to_string(seed));
    ASSERT_TRUE(m.is_object());
    EXPECT_TRUE(m.value("completed", false)) << m.value("halt_reason", std::string());
    EXPECT_FALSE(m.value("fell", true));
    EXPECT_EQ(m.value("unsafe_steps", -1), 0);
    EXPECT_GT(m.value("distance_m", 0.0), 7.0);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace footfall::test
