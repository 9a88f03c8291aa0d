#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/run_cli.hpp"
#include "common/test_data.hpp"
#include "footfall/core/error.hpp"
#include "footfall/eval/map_error.hpp"
#include "footfall/report/report_html.hpp"
#include "report/synthetic_run.hpp"

using namespace footfall;

namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Parses "mean = 4.1 mm, std = 9.0 mm" into metres.
std::pair<double, double> printedMeanStd(const std::string& text) {
  std::smatch m;
  const std::regex re(R"(mean = (-?[0-9.]+) mm, std = ([0-9.]+) mm)");
  if (!std::regex_search(text, m, re)) {
    ADD_FAILURE() << "no mean/std in '" << text << "'";
    return {NAN, NAN};
  }
  return {std::stod(m[1]) / 1000.0, std::stod(m[2]) / 1000.0};
}

}  // namespace

TEST(MapError, StatisticsOfAKnownOffset) {
  const Heightmap truth = test::syntheticTruth();
  Heightmap map = truth;
  // +1 cm on even columns, -1 cm on odd ones: mean 0, std 1 cm, |e| p95 = 1 cm.
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c) map.height(r, c) += c % 2 == 0 ? 0.01f : -0.01f;
  map.height(0, 0) = std::nanf("");
  const auto s = eval::heightErrorStats(map, truth);
  EXPECT_EQ(s.cells, static_cast<std::size_t>(map.geometry.rows * map.geometry.cols - 1));
  EXPECT_NEAR(s.mean_m, 0.0, 2e-5);
  EXPECT_NEAR(s.std_m, 0.01, 1e-5);
  EXPECT_NEAR(s.p95_abs_m, 0.01, 1e-5);
  EXPECT_NEAR(s.coverage, 1.0 - 1.0 / (map.geometry.rows * map.geometry.cols), 1e-12);

  // The region mask selects block tops only: the 6 regions cover cells inside the blocks.
  RegionSet regions;
  regions.regions.push_back(test::blockRegion(0, {1.0, 1.4, -0.5, 0.5, 0.3}));
  const eval::GridMask mask = eval::regionMask(map.geometry, regions);
  // Polygon [1.02, 1.38] x [-0.48, 0.48] at 2 cm cells: 18 columns x 48 rows of cell centres.
  EXPECT_EQ(mask.count(), 18 * 48);
  const auto masked = eval::heightErrorStats(map, truth, &mask);
  EXPECT_EQ(masked.cells, static_cast<std::size_t>(18 * 48));
  eval::GridMask wrong = eval::GridMask::Zero(3, 3);
  EXPECT_THROW(eval::heightErrors(map, truth, &wrong), Error);
}

TEST(MapError, GroundTruthOnAnotherGridIsSampledAtCellCentres) {
  const Heightmap truth = test::syntheticTruth(0.01);
  Heightmap coarse = test::syntheticTruth(0.02);
  const auto s = eval::heightErrorStats(coarse, truth);
  // Same surface sampled at the same points: zero error everywhere both are known.
  EXPECT_GT(s.cells, 1000u);
  EXPECT_NEAR(s.max_abs_m, 0.0, 1e-6);
}

TEST(Figures, WrittenDecodableAndHistogramMatchesMetrics) {
  const auto dir = test::tempDir("report-figures");
  const io::RunRecord rec = test::syntheticRun();
  io::writeRunRecord(dir, rec);
  report::writeReport(io::readRunRecord(dir), dir);
  const Json index = readJsonFile(dir / "figures" / "figures.json");
  std::set<std::string> names;
  for (const auto& f : index.at("figures")) {
    const std::string name = f.at("file");
    names.insert(name);
    const cv::Mat img = cv::imread((dir / "figures" / name).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << name << " does not decode";
    EXPECT_EQ(img.cols, 1000);
    EXPECT_EQ(img.rows, 640);
    // Not blank: a figure has many distinct colours, not just a white page.
    cv::Mat grey;
    cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
    cv::Scalar mean, stddev;
    cv::meanStdDev(grey, mean, stddev);
    EXPECT_GT(stddev[0], 10.0) << name;
  }
  for (const char* n : {"map_error_stereo.png", "map_error_lidar.png", "height_error_histogram_stereo.png",
                        "height_error_histogram_lidar.png", "stage_latency.png", "latency_cdf.png", "topdown_overlay.png"})
    EXPECT_TRUE(names.count(n)) << n;

  // The printed mean/std of each histogram agree with metrics.json to the printed precision.
  const io::RunMetrics metrics = io::readMetrics(dir / "metrics.json");
  for (const auto& f : index.at("figures")) {
    const std::string name = f.at("file");
    if (name.rfind("height_error_histogram_", 0) != 0) continue;
    const auto [mean, std] = printedMeanStd(f.at("values").at("printed"));
    const auto& expected = name == "height_error_histogram_lidar.png" ? metrics.lidar_map_error_m : metrics.map_error_m;
    ASSERT_TRUE(expected.has_value());
    EXPECT_NEAR(mean, expected->mean_m, 0.00005 + 1e-9) << name;
    EXPECT_NEAR(std, expected->std_m, 0.00005 + 1e-9) << name;
    EXPECT_EQ(f.at("values").at("cells").get<std::size_t>(), expected->cells) << name;
  }
  // And the synthetic noise is what the histogram shows: stereo bias 4 mm, sigma 9 mm.
  EXPECT_NEAR(metrics.map_error_m->mean_m, 0.004, 0.001);
  EXPECT_NEAR(metrics.map_error_m->std_m, 0.009, 0.001);
  EXPECT_TRUE(std::filesystem::exists(dir / "report.html"));
}

TEST(Figures, WithoutRegionsTheHistogramCoversTheWholeMap) {
  io::RunRecord rec = test::syntheticRun();
  rec.regions.regions.clear();
  const auto all = eval::heightErrorStats(rec.heightmap, *rec.ground_truth);
  bool found = false;
  for (const auto& f : report::renderFigures(rec))
    if (f.name == "height_error_histogram_stereo.png") {
      found = true;
      EXPECT_EQ(f.values.at("cells").get<std::size_t>(), all.cells);
      EXPECT_NEAR(printedMeanStd(f.values.at("printed")).second, all.std_m, 0.00005 + 1e-9);
    }
  EXPECT_TRUE(found);
}

TEST(Figures, LatencyFiguresNeedReplannings) {
  io::RunRecord rec = test::syntheticRun();
  rec.replans.clear();
  rec.metrics.stage_ms.clear();
  rec.ground_truth.reset();
  const auto figures = report::renderFigures(rec);
  ASSERT_EQ(figures.size(), 1u);
  EXPECT_EQ(figures[0].name, "topdown_overlay.png");
  // Stage bars fall back to the per-replanning stage timings.
  rec = test::syntheticRun();
  rec.metrics.stage_ms.clear();
  for (const auto& f : report::renderFigures(rec))
    if (f.name == "stage_latency.png") {
      EXPECT_DOUBLE_EQ(f.values.at("planning").at("p50_ms").get<double>(), 15.0);
      return;
    }
  ADD_FAILURE() << "no stage_latency.png";
}

TEST(ReportHtml, SelfContainedCompactAndDecimated) {
  const io::RunRecord rec = test::syntheticRun(0.005);  // 600 x 240 = 144000 cells
  report::ReportOptions options;
  options.max_cells = 10000;
  const Json scene = report::sceneJson(rec, {}, options);
  const int rows = scene.at("map").at("rows"), cols = scene.at("map").at("cols");
  EXPECT_LE(rows * cols, 10000 * 1.1);
  EXPECT_NEAR(scene.at("map").at("resolution_m").get<double>(), 0.005 * 4, 1e-12);
  EXPECT_EQ(scene.at("truth").at("rows"), rows);
  EXPECT_EQ(scene.at("replans").size(), 3u);
  EXPECT_EQ(scene.at("steps").size(), rec.steps.size());

  const std::string html = report::reportHtml(rec, report::renderFigures(rec));
  // Nothing fetched from elsewhere: no external script, stylesheet or image.
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  EXPECT_EQ(html.find("href=\"http"), std::string::npos);
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_NE(html.find("id=\"footfall-data\""), std::string::npos);
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);
  if (report::viewerAvailable()) {
    EXPECT_NE(html.find("id=\"timeline\""), std::string::npos);
  }
  // Quantised heights keep the full-resolution page small: well under 3 MB here.
  EXPECT_LT(html.size(), 3u << 20);
}

TEST(ReportHtml, QuantisedHeightsDecodeWithinAStep) {
  const io::RunRecord rec = test::syntheticRun();
  const Json map = report::sceneJson(rec, {}).at("map");
  const double offset = map.at("z_offset_m"), step = map.at("z_step_m");
  EXPECT_LT(step, 2e-5);  // < 0.02 mm for a 0.7 m height range
  // Decode the base64 uint16 values of the first row and compare.
  const std::string b64 = map.at("heights");
  auto val = [](char ch) -> int {
    if (ch >= 'A' && ch <= 'Z') return ch - 'A';
    if (ch >= 'a' && ch <= 'z') return ch - 'a' + 26;
    if (ch >= '0' && ch <= '9') return ch - '0' + 52;
    return ch == '+' ? 62 : 63;
  };
  std::vector<std::uint8_t> bytes;
  for (std::size_t i = 0; i + 3 < b64.size(); i += 4) {
    const unsigned v = (val(b64[i]) << 18) | (val(b64[i + 1]) << 12) | (b64[i + 2] == '=' ? 0 : val(b64[i + 2]) << 6) |
                       (b64[i + 3] == '=' ? 0 : val(b64[i + 3]));
    bytes.push_back(static_cast<std::uint8_t>(v >> 16));
    if (b64[i + 2] != '=') bytes.push_back(static_cast<std::uint8_t>(v >> 8));
    if (b64[i + 3] != '=') bytes.push_back(static_cast<std::uint8_t>(v));
  }
  ASSERT_EQ(bytes.size(), static_cast<std::size_t>(2 * rec.heightmap.geometry.rows * rec.heightmap.geometry.cols));
  int unknown = 0;
  for (int c = 0; c < rec.heightmap.geometry.cols; ++c) {
    const int q = bytes[2 * c] | (bytes[2 * c + 1] << 8);
    const float h = rec.heightmap.height(0, c);
    if (std::isnan(h)) {
      EXPECT_EQ(q, 0xFFFF);
      ++unknown;
    } else {
      EXPECT_NEAR(offset + q * step, h, step * 0.51);
    }
  }
  EXPECT_GT(unknown, 0);
}

TEST(ReportCli, RegeneratesReportOfARunFolder) {
  const auto dir = test::tempDir("report-cli");
  io::writeRunRecord(dir, test::syntheticRun());
  const std::string metrics_before = slurp(dir / "metrics.json");
  const auto r = test::runCli("report \"" + dir.string() + "\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, (dir / "report.html").string() + "\n");
  EXPECT_TRUE(std::filesystem::exists(dir / "figures" / "topdown_overlay.png"));
  EXPECT_GT(std::filesystem::file_size(dir / "report.html"), 10000u);
  EXPECT_EQ(slurp(dir / "metrics.json"), metrics_before);  // inputs untouched

  const auto missing = test::runCli("report \"" + (dir / "nope").string() + "\"");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("does not exist"), std::string::npos) << missing.err;
  std::ofstream(dir / "plans.jsonl", std::ios::app) << "{not json\n";
  const auto bad = test::runCli("report \"" + dir.string() + "\"");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("plans.jsonl:4"), std::string::npos) << bad.err;
}
