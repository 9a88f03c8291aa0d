// report_probe REPORT.html [--screenshot F.png] [--timeline K] [--color-mode height|error]
//              [--max-open-s S] [--max-size-mb M] [--json F]
// Opens a report in headless Chromium (offline, file://) and prints its size, how long it took
// until the viewer had drawn the scene, and every console error. Exit 0 when the page opened
// cleanly within the limits, 1 when it did not, 2 for bad arguments.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "browser/report_page.hpp"

namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

int fail(int code, const std::string& message) {
  std::cerr << "report_probe: " << message << "\n";
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Open a footfall report.html in headless Chromium and measure it"};
  std::string report, screenshot, json_path, color_mode;
  int timeline = -1;
  double max_open_s = 0.0, max_size_mb = 0.0;
  bool force = false;
  app.add_option("report", report, "report.html, or a run folder that holds one")->required();
  app.add_option("--screenshot", screenshot, "save the page as PNG after opening (and stepping)");
  app.add_option("--timeline", timeline, "step the timeline slider to replanning K (0-based) first");
  app.add_option("--color-mode", color_mode, "terrain colouring before the screenshot")->check(CLI::IsMember({"height", "error"}));
  app.add_option("--max-open-s", max_open_s, "fail when opening takes longer (0: no limit)");
  app.add_option("--max-size-mb", max_size_mb, "fail when the file is larger (0: no limit)");
  app.add_option("--json", json_path, "write the measurements as JSON");
  app.add_flag("--force", force, "overwrite an existing screenshot or JSON file");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  fs::path html = report;
  if (fs::is_directory(html)) html /= "report.html";
  if (!fs::is_regular_file(html)) return fail(2, "no report at " + html.string());
  for (const std::string& out : {screenshot, json_path})
    if (!out.empty() && fs::exists(out) && !force) return fail(2, out + " exists (use --force to overwrite)");
  if (footfall::test::chromiumPath().empty()) return fail(1, "chromium is not installed (scripts/install-deps.sh installs it)");

  const double size_mb = static_cast<double>(fs::file_size(html)) / (1024.0 * 1024.0);
  std::error_code ec;
  const fs::path scratch = fs::temp_directory_path() / ("footfall-report-probe-" + std::to_string(::getpid()));
  fs::create_directories(scratch);
  Json result = {{"report", fs::absolute(html).string()}, {"size_mb", size_mb}};
  int code = 0;
  try {
    footfall::test::ReportPage page(scratch, fs::absolute(html));
    result["loaded"] = page.loaded();
    result["ready"] = page.ready();
    result["open_s"] = page.openSeconds();
    if (page.ready()) {
      result["replannings"] = page.evaluate("window.footfallViewer.replanCount");
      if (timeline >= 0) {
        page.evaluate("((v) => { const s = document.getElementById('timeline'); s.value = String(v);"
                      " s.dispatchEvent(new Event('input', {bubbles: true})); })(" + std::to_string(timeline) + ")");
      }
      if (!color_mode.empty()) {
        page.evaluate("((m) => { const s = document.getElementById('color-mode'); s.value = m;"
                      " s.dispatchEvent(new Event('change')); })('" + color_mode + "')");
      }
      result["state"] = page.evaluate("window.footfallViewer.state()");
      if (!screenshot.empty()) {
        const auto png = page.screenshotPng();
        std::ofstream(screenshot, std::ios::binary).write(reinterpret_cast<const char*>(png.data()),
                                                          static_cast<std::streamsize>(png.size()));
      }
    }
    result["problems"] = page.problems();
  } catch (const std::exception& e) {
    fs::remove_all(scratch, ec);
    return fail(1, std::string("chromium: ") + e.what());
  }
  fs::remove_all(scratch, ec);

  std::printf("%s: %.1f MB, viewer ready after %.2f s in headless Chromium, %zu page problem(s)\n",
              html.string().c_str(), size_mb, result["open_s"].get<double>(), result["problems"].size());
  for (const auto& p : result["problems"]) std::cerr << "  page problem: " << p.get<std::string>() << "\n";
  if (!result["ready"].get<bool>()) code = fail(1, "the viewer never became ready");
  if (!result["problems"].empty()) code = 1;
  if (max_open_s > 0.0 && result["open_s"].get<double>() > max_open_s)
    code = fail(1, "opening took longer than " + std::to_string(max_open_s) + " s");
  if (max_size_mb > 0.0 && size_mb > max_size_mb) code = fail(1, "the report is larger than " + std::to_string(max_size_mb) + " MB");
  if (!json_path.empty()) std::ofstream(json_path) << result.dump(2) << "\n";
  return code;
}
