// Opens the report.html of a short synthetic walk in headless Chromium (offline, file://) and
// checks what a person would: the page loads without errors, the terrain is drawn, and the
// timeline steps through the replannings.

#include <chrono>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "browser/report_page.hpp"
#include "common/test_data.hpp"
#include "footfall/report/report_html.hpp"
#include "report/synthetic_run.hpp"

using namespace footfall;
using Json = nlohmann::json;

namespace {

struct Coverage {
  double non_background = 0.0;  ///< fraction of pixels that differ from the clear colour
  std::size_t colours = 0;      ///< distinct colours (4 bits per channel)
};

// The 3D view's clear colour is #1d2229.
Coverage analyse(const cv::Mat& img, const cv::Rect& roi) {
  Coverage c;
  std::set<int> colours;
  std::size_t differ = 0, total = 0;
  for (int y = roi.y; y < roi.y + roi.height; ++y)
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);  // BGR
      ++total;
      if (std::abs(p[0] - 0x29) + std::abs(p[1] - 0x22) + std::abs(p[2] - 0x1d) > 24) ++differ;
      colours.insert((p[2] >> 4) << 8 | (p[1] >> 4) << 4 | (p[0] >> 4));
    }
  c.non_background = total ? static_cast<double>(differ) / total : 0.0;
  c.colours = colours.size();
  return c;
}

}  // namespace

TEST(ReportBrowser, OpensOfflineDrawsTerrainAndStepsTheTimeline) {
  if (test::chromiumPath().empty()) GTEST_SKIP() << "chromium is not installed (scripts/install-deps.sh installs it)";
  if (!report::viewerAvailable()) GTEST_SKIP() << "this build has no 3D viewer (npm was not found at build time)";
  const auto dir = test::tempDir("browser");
  const io::RunRecord rec = test::syntheticRun(0.01);
  report::writeReport(rec, dir);
  const auto html = std::filesystem::absolute(dir / "report.html");

  test::ReportPage page(dir, html);
  ASSERT_TRUE(page.loaded()) << "the page never fired its load event";
  for (const auto& p : page.problems()) ADD_FAILURE() << "page problem while loading: " << p;
  ASSERT_TRUE(page.ready()) << "the viewer never became ready";
  const std::size_t load_problems = page.problems().size();
  const Json state0 = page.evaluate("window.footfallViewer.state()");
  ASSERT_TRUE(page.evaluate("window.footfallViewer.webgl").get<bool>()) << "no WebGL in headless chromium";
  EXPECT_EQ(page.evaluate("window.footfallViewer.replanCount").get<int>(), 3);
  EXPECT_GT(state0.at("triangles").get<int>(), 10000);
  EXPECT_EQ(state0.at("visibleSteps").get<int>(), static_cast<int>(rec.steps.size()));
  std::cout << "report opened in " << page.openSeconds() << " s (viewer ready at "
            << page.evaluate("window.footfallViewer.readyMs").get<double>() << " ms page time)\n";

  // The 3D view: where it is on the page, and what it shows.
  const Json rect = page.evaluate("(() => { const r = document.querySelector('#view canvas').getBoundingClientRect();"
                                  " return [r.x, r.y, r.width, r.height]; })()");
  const cv::Rect view(rect[0].get<int>(), rect[1].get<int>(), rect[2].get<int>(), rect[3].get<int>());
  ASSERT_GT(view.area(), 200 * 200);
  const cv::Mat first = page.screenshot();
  ASSERT_FALSE(first.empty());
  cv::imwrite((dir / "screenshot_end.png").string(), first);
  const cv::Rect roi = view & cv::Rect(0, 0, first.cols, first.rows);
  const Coverage c = analyse(first, roi);
  EXPECT_GT(c.non_background, 0.25) << "the terrain covers too little of the view";
  EXPECT_GT(c.colours, 40u) << "the view is (nearly) one colour";

  // Step the slider like a user (set the value, fire 'input') through every replanning.
  const char* step_js =
      "((v) => { const s = document.getElementById('timeline'); s.value = String(v);"
      " s.dispatchEvent(new Event('input', {bubbles: true}));"
      " return {label: document.getElementById('timeline-label').textContent, state: window.footfallViewer.state()}; })";
  std::set<std::string> labels;
  for (int v = 0; v < 3; ++v) {
    const Json r = page.evaluate(std::string(step_js) + "(" + std::to_string(v) + ")");
    const std::string label = r.at("label");
    labels.insert(label);
    EXPECT_NE(label.find("replanning " + std::to_string(v + 1) + "/3"), std::string::npos) << label;
    EXPECT_EQ(r.at("state").at("value").get<int>(), v);
    EXPECT_EQ(r.at("state").at("planSteps").get<int>(), static_cast<int>(rec.replans[static_cast<std::size_t>(v)].plan.steps.size()));
    EXPECT_EQ(r.at("state").at("regions").get<int>(), static_cast<int>(rec.replans[static_cast<std::size_t>(v)].regions.regions.size()));
    int done = 0;
    for (const auto& s : rec.steps) done += s.time_s <= rec.replans[static_cast<std::size_t>(v)].time_s ? 1 : 0;
    EXPECT_EQ(r.at("state").at("visibleSteps").get<int>(), done);
  }
  EXPECT_EQ(labels.size(), 3u);
  // The next button steps too.
  const Json after = page.evaluate(
      "(() => { document.getElementById('next').click(); return window.footfallViewer.state(); })()");
  EXPECT_EQ(after.at("value").get<int>(), 3);  // past the last replanning: the end of the run
  page.evaluate(std::string(step_js) + "(1)");
  const cv::Mat planned = page.screenshot();
  cv::imwrite((dir / "screenshot_replan.png").string(), planned);
  EXPECT_GT(cv::norm(planned(roi), first(roi), cv::NORM_L1), 1000.0) << "stepping the timeline changed nothing on screen";

  // Colour by error against ground truth.
  const Json mode = page.evaluate(
      "(() => { const s = document.getElementById('color-mode'); s.value = 'error';"
      " s.dispatchEvent(new Event('change')); return window.footfallViewer.state().colorMode; })()");
  EXPECT_EQ(mode.get<std::string>(), "error");
  const cv::Mat error_view = page.screenshot();
  cv::imwrite((dir / "screenshot_error.png").string(), error_view);
  EXPECT_GT(cv::norm(error_view(roi), planned(roi), cv::NORM_L1), 1000.0);
  EXPECT_GT(analyse(error_view, roi).non_background, 0.25);

  for (std::size_t i = load_problems; i < page.problems().size(); ++i) ADD_FAILURE() << "page problem: " << page.problems()[i];
}
