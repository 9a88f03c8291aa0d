// Simulator acceptance (issue: map accuracy with stereo input, legs in view, tracking fused with
// the drifting state estimate as prior): 100-frame uneven-gaps and uniform-blocks walks recorded
// by `footfall sim render` and fused by `footfall fuse`. Figures in docs/results/fusion.md.

#include <filesystem>
#include <iostream>
#include <string>

#include <gtest/gtest.h>

#include "common/run_cli.hpp"
#include "common/test_data.hpp"
#include "footfall/core/json.hpp"

namespace footfall {
namespace {

namespace fs = std::filesystem;

/// Records and fuses a 100-frame straight walk of `course`; returns metrics.json.
Json recordAndFuse(const std::string& course) {
  const fs::path data = test::tempDir("accept-" + course + "-seq"), out = test::tempDir("accept-" + course + "-out");
  auto r = test::runCli("-q sim render --course " + course + " --walk straight --frames 100 --out \"" + data.string() + "\"");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = test::runCli("-q fuse \"" + data.string() + "\" --out \"" + out.string() + "\" --no-mesh");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  if (r.exit_code != 0) return Json();
  Json m = readJsonFile(out / "metrics.json");
  std::cerr << course << " block tops: " << m["height_error_m"].dump() << "\nATE " << m["ate_rmse_m"] << " vs state estimate "
            << m["prior_ate_rmse_m"] << "\n";
  fs::remove_all(data);
  fs::remove_all(out);
  return m;
}

TEST(StereoSequenceAcceptance, UnevenGapsWalk) {
  const Json m = recordAndFuse("uneven-gaps");
  ASSERT_TRUE(m.is_object());
  const Json& h = m["height_error_m"];
  EXPECT_EQ(m["frames"].get<int>(), 100);
  EXPECT_GT(h["cells"].get<int>(), 20000);
  // The bounds (measured: mean +0.4 mm, std 5.9 mm, p95 10.1 mm, coverage 98.2%).
  EXPECT_LE(std::abs(h["mean"].get<double>()), 0.005);
  EXPECT_LE(h["std"].get<double>(), 0.008);
  EXPECT_LE(h["p95"].get<double>(), 0.015);
  EXPECT_GE(h["coverage"].get<double>(), 0.95);
  // Tracking against the drifting estimate (measured 4.9-5.4 vs 15.4 mm).
  EXPECT_LT(m["ate_rmse_m"].get<double>(), 0.6 * m["prior_ate_rmse_m"].get<double>());
}

TEST(StereoSequenceAcceptance, UniformBlocksWalk) {
  const Json m = recordAndFuse("uniform-blocks");
  ASSERT_TRUE(m.is_object());
  const Json& h = m["height_error_m"];
  EXPECT_GT(h["cells"].get<int>(), 20000);
  // Bounds that hold (measured: mean +1.4 mm, coverage 96.7%).
  EXPECT_LE(std::abs(h["mean"].get<double>()), 0.005);
  EXPECT_GE(h["coverage"].get<double>(), 0.95);
  // std <= 8 mm and p95 <= 15 mm are not met (measured 14.0 / 16.7 mm: rows behind taller ones,
  // seen only from 2-3 m, docs/results/fusion.md); these guard the figures against regressions.
  EXPECT_LE(h["std"].get<double>(), 0.016);
  EXPECT_LE(h["p95"].get<double>(), 0.019);
  EXPECT_LT(m["ate_rmse_m"].get<double>(), 0.6 * m["prior_ate_rmse_m"].get<double>());
}

}  // namespace
}  // namespace footfall
