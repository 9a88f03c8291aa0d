#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "common/run_cli.hpp"
#include "footfall/io/heightmap_io.hpp"
#include "footfall/io/regions_json.hpp"
#include "footfall/terrain/block_field.hpp"

using namespace footfall;

namespace {
std::filesystem::path writeBlockMap(const std::filesystem::path& dir) {
  terrain::BlockField field;
  terrain::Block a, b;
  a.center = {0.3, 0.3};
  a.size = {0.4, 0.4};
  b = a;
  b.center = {0.72, 0.3};
  b.top_height_m = 0.35;
  field.blocks = {a, b};
  io::writeHeightmap(dir / "map.yaml", field.rasterize(GridGeometry::covering(0, 1, 0, 0.6, 0.01)));
  return dir / "map.yaml";
}
}  // namespace

TEST(Cli, SegmentWritesRegionsAndOverlay) {
  const auto dir = test::tempDir("cli-segment");
  const auto map = writeBlockMap(dir);
  const auto r = test::runCli("segment \"" + map.string() + "\" --out \"" + (dir / "regions.json").string() + "\" --overlay \"" +
                              (dir / "regions.png").string() + "\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("2 regions"), std::string::npos) << r.out;
  const RegionSet regions = io::readRegions(dir / "regions.json");
  ASSERT_EQ(regions.regions.size(), 2u);
  EXPECT_NEAR(regions.regions[0].area_m2, 0.16, 1e-9);
  EXPECT_GT(std::filesystem::file_size(dir / "regions.png"), 100u);
  // the paper's convex hull baseline on the same map, and a config override
  const auto h = test::runCli("segment \"" + map.string() + "\" --out \"" + (dir / "hull.json").string() +
                              "\" --shape hull --set terrain.min_region_area_m2=0.2");
  ASSERT_EQ(h.exit_code, 0) << h.err;
  EXPECT_TRUE(io::readRegions(dir / "hull.json").regions.empty()) << "both blocks are below the raised minimum area";
  // --window segments only the cells inside it (here the first block alone)
  const auto w = test::runCli("segment \"" + map.string() + "\" --out \"" + (dir / "window.json").string() + "\" --window 0,0,0.5,0.6");
  ASSERT_EQ(w.exit_code, 0) << w.err;
  const RegionSet windowed = io::readRegions(dir / "window.json");
  ASSERT_EQ(windowed.regions.size(), 1u);
  EXPECT_NEAR(windowed.regions[0].area_m2, 0.16, 1e-9);
  for (const auto& v : windowed.regions[0].polygon.vertices()) EXPECT_LE(v.x(), 0.5 + 1e-9);
}

TEST(Cli, SegmentBadInputIsAClearError) {
  const auto dir = test::tempDir("cli-segment-bad");
  auto r = test::runCli("segment \"" + (dir / "missing.yaml").string() + "\" --out \"" + (dir / "r.json").string() + "\"");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing.yaml"), std::string::npos) << r.err;
  std::ofstream(dir / "bad.yaml") << "footfall_heightmap: 1\nrows: [oops\n";
  r = test::runCli("segment \"" + (dir / "bad.yaml").string() + "\" --out \"" + (dir / "r.json").string() + "\"");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "r.json"));
  const auto map = writeBlockMap(dir);
  r = test::runCli("segment \"" + map.string() + "\" --out \"" + map.string() + "\"");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("refusing"), std::string::npos) << r.err;
  r = test::runCli("segment \"" + map.string() + "\" --out \"" + (dir / "r.json").string() + "\" --window 0.5,0,0.2,0.6");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--window"), std::string::npos) << r.err;
  r = test::runCli("segment \"" + map.string() + "\" --out \"" + (dir / "r.json").string() + "\" --window 5,5,6,6");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("does not overlap"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "r.json"));
  r = test::runCli("segment \"" + map.string() + "\" --out \"" + (dir / "r.json").string() + "\" --set terrain.max_slope_deg=120");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("max_slope_deg"), std::string::npos) << r.err;
}

namespace {

/// The verdicts of `eval regions --json` on the flat course's ground-truth regions: safe, covering,
/// on the true plane.
void expectExactRegionsOfTheFlatCourse(const std::filesystem::path& eval_json) {
  std::ifstream in(eval_json);
  const Json j = Json::parse(in);
  EXPECT_EQ(j.at("unsupported_area_m2").get<double>(), 0.0);
  EXPECT_GE(j.at("coverage").get<double>(), 0.8);
  EXPECT_LT(j.at("max_normal_error_deg").get<double>(), 1.0);
  EXPECT_LT(j.at("max_height_error_m").get<double>(), 0.005);
}

}  // namespace

TEST(Cli, EvalRegionsOnASimulatedCourse) {
  const auto dir = test::tempDir("cli-eval-regions");
  auto r = test::runCli("sim heightmap --course flat --out \"" + (dir / "gt").string() + "\" --resolution 0.02");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::runCli("segment \"" + (dir / "gt" / "heightmap.yaml").string() + "\" --out \"" + (dir / "regions.json").string() + "\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::runCli("eval regions \"" + (dir / "regions.json").string() + "\" --course flat --include-floor --coverage-spacing 0.1 --spacing 0.05 --json \"" +
                   (dir / "eval.json").string() + "\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expectExactRegionsOfTheFlatCourse(dir / "eval.json");
  r = test::runCli("eval regions \"" + (dir / "regions.json").string() + "\" --course no-such-course");
  EXPECT_EQ(r.exit_code, 2);
}

TEST(Cli, EvalRegionsAgainstAGroundTruthRasterAndItsBadInput) {
  const auto dir = test::tempDir("cli-eval-truth");
  auto r = test::runCli("sim heightmap --course flat --out \"" + (dir / "gt").string() + "\" --resolution 0.02");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string map = (dir / "gt" / "heightmap.yaml").string(), regions = (dir / "regions.json").string();
  r = test::runCli("segment \"" + map + "\" --out \"" + regions + "\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The course's own raster as the truth: the same verdicts as the analytic course.
  r = test::runCli("eval regions \"" + regions + "\" --truth \"" + map + "\" --include-floor --coverage-spacing 0.1 --spacing 0.05 --json \"" +
                   (dir / "eval.json").string() + "\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expectExactRegionsOfTheFlatCourse(dir / "eval.json");

  const auto neither = test::runCli("eval regions \"" + regions + "\"");
  EXPECT_EQ(neither.exit_code, 2);
  EXPECT_EQ(test::countLines(neither.err), 1) << neither.err;
  EXPECT_NE(neither.err.find("--truth"), std::string::npos) << neither.err;
  const auto both = test::runCli("eval regions \"" + regions + "\" --course flat --truth \"" + map + "\"");
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_EQ(test::countLines(both.err), 1) << both.err;
  const auto missing = test::runCli("eval regions \"" + regions + "\" --truth \"" + (dir / "none.yaml").string() + "\"");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("none.yaml"), std::string::npos) << missing.err;
  std::ofstream(dir / "bad.yaml") << "footfall_heightmap: [not, a, map\n";
  const auto malformed = test::runCli("eval regions \"" + regions + "\" --truth \"" + (dir / "bad.yaml").string() + "\"");
  EXPECT_EQ(malformed.exit_code, 2);
  EXPECT_EQ(test::countLines(malformed.err), 1) << malformed.err;
}
