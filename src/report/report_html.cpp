#include "footfall/report/report_html.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>

#include <fmt/format.h>

#include "footfall/core/error.hpp"

#if FOOTFALL_REPORT_VIEWER
namespace footfall::report::detail {
extern const char* const kViewerScript;
extern const std::size_t kViewerScriptSize;
}  // namespace footfall::report::detail
#endif

namespace footfall::report {
namespace {

constexpr std::uint16_t kUnknown = 0xFFFF;

std::string base64(const std::uint8_t* data, std::size_t size) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < size; i += 3) {
    const unsigned v = (data[i] << 16) | (data[i + 1] << 8) | data[i + 2];
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < size) {
    const unsigned v = (data[i] << 16) | (i + 1 < size ? data[i + 1] << 8 : 0);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < size ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

template <class T>
std::string base64Of(const std::vector<T>& values) {
  static_assert(std::endian::native == std::endian::little, "the viewer reads little-endian typed arrays");
  return base64(reinterpret_cast<const std::uint8_t*>(values.data()), values.size() * sizeof(T));
}

// Coordinates to 0.1 mm: plenty for display, and short in JSON.
double r4(double v) { return std::round(v * 1e4) / 1e4; }
Json point(const Eigen::Vector3d& p) { return Json::array({r4(p.x()), r4(p.y()), r4(p.z())}); }

// The decimated display grid: every `factor`-th cell of the map (DESIGN.md: keep the page
// small whatever the map resolution).
struct DisplayGrid {
  GridGeometry geometry;
  std::vector<float> height;  ///< rows x cols, NaN = unknown
};

DisplayGrid displayGrid(const Heightmap& map, int max_cells) {
  const GridGeometry& g = map.geometry;
  const double cells = static_cast<double>(g.rows) * g.cols;
  const int factor = std::max(1, static_cast<int>(std::ceil(std::sqrt(cells / std::max(1, max_cells)))));
  DisplayGrid d;
  d.geometry.origin = g.origin;
  d.geometry.resolution_m = g.resolution_m * factor;
  d.geometry.rows = (g.rows + factor - 1) / factor;
  d.geometry.cols = (g.cols + factor - 1) / factor;
  d.height.assign(static_cast<std::size_t>(d.geometry.rows) * d.geometry.cols, std::nanf(""));
  for (int r = 0; r < d.geometry.rows; ++r)
    for (int c = 0; c < d.geometry.cols; ++c) {
      // The original cell nearest the display cell's centre; any known cell of the block if
      // that one is unknown (so thin decimation never opens holes that are not there).
      const int r0 = r * factor, c0 = c * factor;
      const int rc = std::min(g.rows - 1, r0 + factor / 2), cc = std::min(g.cols - 1, c0 + factor / 2);
      float h = map.height(rc, cc);
      for (int dr = 0; !std::isfinite(h) && dr < factor && r0 + dr < g.rows; ++dr)
        for (int dc = 0; !std::isfinite(h) && dc < factor && c0 + dc < g.cols; ++dc) h = map.height(r0 + dr, c0 + dc);
      d.height[static_cast<std::size_t>(r) * d.geometry.cols + c] = h;
    }
  return d;
}

Json quantisedGrid(const GridGeometry& g, const std::vector<float>& height) {
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (float h : height)
    if (std::isfinite(h)) lo = std::min(lo, h), hi = std::max(hi, h);
  if (!(hi >= lo)) lo = hi = 0.0f;
  // 65534 levels over the height range, never coarser than needed: at 0.5 m range a level
  // is 8 um, far below any map error worth showing.
  const double step = std::max(1e-6, (static_cast<double>(hi) - lo) / 65534.0);
  std::vector<std::uint16_t> q(height.size(), kUnknown);
  for (std::size_t i = 0; i < height.size(); ++i)
    if (std::isfinite(height[i]))
      q[i] = static_cast<std::uint16_t>(std::clamp<long>(std::lround((height[i] - lo) / step), 0, 65534));
  return {{"rows", g.rows},
          {"cols", g.cols},
          {"resolution_m", g.resolution_m},
          {"origin", {g.origin.x(), g.origin.y()}},
          {"z_offset_m", lo},
          {"z_step_m", step},
          {"heights", base64Of(q)}};
}

Json regionsJson(const RegionSet& set) {
  Json out = Json::array();
  for (const auto& r : set.regions) {
    Json poly = Json::array();
    for (const auto& v : r.polygon.vertices()) {
      const auto z = r.plane.heightAt(v.x(), v.y());
      poly.push_back(point(Eigen::Vector3d(v.x(), v.y(), z ? *z : 0.0)));
    }
    out.push_back({{"id", r.id}, {"poly", poly}});
  }
  return out;
}

Json stepJson(const Footstep& s) {
  return {{"side", std::string(toString(s.side))}, {"p", point(s.position)}, {"yaw", r4(s.yaw_rad)}, {"n", point(s.normal)}};
}

Json samplesBase64(const std::vector<io::TrajectorySample>& samples) {
  std::vector<float> v;
  v.reserve(samples.size() * 4);
  for (const auto& s : samples) {
    v.push_back(static_cast<float>(s.time_s));
    for (int k = 0; k < 3; ++k) v.push_back(static_cast<float>(s.T_world_body.translation()(k)));
  }
  return base64Of(v);
}

std::string htmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// Text inside <script>: "</script" (any case) would end the element early. In the JSON and the
// bundle it can only occur inside string literals, where "<\/" means the same.
std::string scriptSafe(std::string s) {
  for (std::size_t pos = 0; (pos = s.find("</", pos)) != std::string::npos; pos += 3) {
    std::string tag = s.substr(pos + 2, 6);
    std::transform(tag.begin(), tag.end(), tag.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (tag == "script") s.replace(pos, 2, "<\\/");
  }
  return s;
}

constexpr const char* kStyle = R"css(
:root { color-scheme: dark; }
* { box-sizing: border-box; }
body { margin: 0; font: 14px/1.4 system-ui, sans-serif; background: #15181d; color: #e6e6e6; }
header { padding: 10px 16px; background: #0e1014; display: flex; gap: 16px; align-items: baseline; }
header h1 { font-size: 18px; margin: 0; }
header span { color: #9aa3ad; }
#main { position: relative; height: 68vh; min-height: 360px; }
#view { position: absolute; inset: 0; }
#view canvas { display: block; }
.panel { position: absolute; background: rgba(14,16,20,0.86); border: 1px solid #2c323a; border-radius: 6px; padding: 8px 10px; }
#stats { top: 10px; left: 10px; max-width: 360px; }
#stats th { text-align: left; color: #9aa3ad; font-weight: normal; padding-right: 10px; }
#controls { top: 10px; right: 10px; width: 270px; }
#controls label { display: block; margin: 3px 0; }
#legend-bar { height: 12px; border: 1px solid #555; margin: 4px 0 2px; }
.ends { display: flex; justify-content: space-between; color: #9aa3ad; font-size: 12px; }
.swatch { display: inline-block; width: 14px; height: 10px; margin-right: 5px; vertical-align: middle; }
#timeline-bar { padding: 8px 16px; background: #0e1014; display: flex; gap: 10px; align-items: center; }
#timeline { flex: 1; }
#timeline-label { min-width: 40%; color: #cfd6dd; }
.nogl { padding: 40px; color: #ffb4a8; }
#figures { display: grid; grid-template-columns: repeat(auto-fill, minmax(460px, 1fr)); gap: 12px; padding: 16px; }
#figures figure { margin: 0; background: #fff; border-radius: 4px; padding: 4px; }
#figures img { width: 100%; display: block; }
#figures figcaption { color: #333; font-size: 12px; padding: 2px 4px; }
)css";

constexpr const char* kBody = R"html(
<div id="main">
  <div id="view"></div>
  <div id="stats" class="panel"></div>
  <div id="controls" class="panel">
    <label>colour by <select id="color-mode"><option value="height">height</option><option value="error">error vs ground truth</option></select></label>
    <div id="legend-title">height</div>
    <div id="legend-bar"></div>
    <div class="ends"><span id="legend-lo"></span><span id="legend-hi"></span></div>
    <label><input type="checkbox" id="show-truth"> ground-truth course</label>
    <label><input type="checkbox" id="show-regions" checked> safe regions</label>
    <label><input type="checkbox" id="show-steps" checked> executed footsteps</label>
    <div><span class="swatch" style="background:#2b7bff"></span>left
      <span class="swatch" style="background:#ff9f1c;margin-left:8px"></span>right
      <span class="swatch" style="background:#ff1744;margin-left:8px"></span>unsafe</div>
    <div><span class="swatch" style="background:#00e5a0"></span>regions
      <span class="swatch" style="background:#76ff03;margin-left:8px"></span>stance
      <span class="swatch" style="background:#fff;margin-left:8px"></span>plan</div>
    <div><span class="swatch" style="background:#ffeb3b"></span>camera frustum</div>
  </div>
</div>
<div id="timeline-bar">
  <button id="prev" title="previous replanning">&#9664;</button>
  <input type="range" id="timeline" min="0" max="0" value="0">
  <button id="next" title="next replanning">&#9654;</button>
  <span id="timeline-label"></span>
</div>
)html";

}  // namespace

bool viewerAvailable() { return FOOTFALL_REPORT_VIEWER != 0; }

Json sceneJson(const io::RunRecord& rec, const std::vector<Figure>& figures, const ReportOptions& options) {
  if (options.max_cells < 16) fail(ErrorCategory::Input, "report max_cells must be at least 16, got {}", options.max_cells);
  rec.heightmap.validate();
  if (rec.heightmap.geometry.rows < 2 || rec.heightmap.geometry.cols < 2)
    fail(ErrorCategory::Input, "the run's heightmap is empty ({}x{} cells)", rec.heightmap.geometry.rows, rec.heightmap.geometry.cols);
  const DisplayGrid grid = displayGrid(rec.heightmap, options.max_cells);
  Json scene;
  scene["metrics"] = io::metricsToJson(rec.metrics);
  scene["map"] = quantisedGrid(grid.geometry, grid.height);
  if (rec.ground_truth) {
    // Ground truth on the display grid, so the viewer computes the error per vertex.
    std::vector<float> truth(grid.height.size(), std::nanf(""));
    for (int r = 0; r < grid.geometry.rows; ++r)
      for (int c = 0; c < grid.geometry.cols; ++c) {
        const Eigen::Vector2d p = grid.geometry.cellCenter(r, c);
        const auto h = rec.ground_truth->heightAt(p.x(), p.y());
        if (h) truth[static_cast<std::size_t>(r) * grid.geometry.cols + c] = static_cast<float>(*h);
      }
    scene["truth"] = quantisedGrid(grid.geometry, truth);
  } else {
    scene["truth"] = nullptr;
  }
  scene["regions"] = regionsJson(rec.regions);
  Json steps = Json::array();
  for (const auto& s : rec.steps) {
    Json j = stepJson(s.step);
    j["t"] = r4(s.time_s);
    j["plan"] = s.plan_index;
    j["safe"] = s.safety.safe;
    j["supported"] = r4(s.safety.supported_fraction);
    j["height_error_m"] = r4(s.safety.height_error_m);
    steps.push_back(std::move(j));
  }
  scene["steps"] = steps;
  Json replans = Json::array();
  for (const auto& r : rec.replans) {
    Json stance = Json::array(), plan = Json::array();
    for (const auto& s : r.predicted_stance) stance.push_back(stepJson(s));
    for (const auto& s : r.plan.steps) plan.push_back(stepJson(s));
    Json cam = nullptr;
    if (r.T_world_camera) {
      const Eigen::Matrix3d R = r.T_world_camera->linear();
      Json rot = Json::array();
      for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) rot.push_back(r4(R(i, k)));
      cam = {{"p", point(r.T_world_camera->translation())}, {"R", rot}};
    }
    replans.push_back({{"index", r.index},
                       {"time_s", r4(r.time_s)},
                       {"swing_side", std::string(toString(r.swing_side))},
                       {"accepted", r.accepted},
                       {"late", r.late},
                       {"latency_ms", r4(r.latency_ms)},
                       {"stance", stance},
                       {"plan", plan},
                       {"regions", regionsJson(r.regions)},
                       {"cam", cam},
                       {"goal", r.goal ? point(*r.goal) : Json(nullptr)}});
  }
  scene["replans"] = replans;
  scene["trajectory"] = samplesBase64(rec.trajectory);
  scene["camera_trajectory"] = samplesBase64(rec.camera_trajectory);
  scene["camera_fov_deg"] = {rec.metrics.camera_fov_x_deg, rec.metrics.camera_fov_y_deg};
  Json names = Json::array();
  for (const auto& f : figures) names.push_back(f.name);
  scene["figures"] = names;
  return scene;
}

std::string reportHtml(const io::RunRecord& rec, const std::vector<Figure>& figures, const ReportOptions& options) {
  const std::string title =
      options.title.empty() ? fmt::format("footfall run: {}", rec.metrics.course.empty() ? "unnamed course" : rec.metrics.course)
                            : options.title;
  std::string html;
  html.reserve(1 << 20);
  html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  html += "<title>" + htmlEscape(title) + "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n";
  const auto& m = rec.metrics;
  html += fmt::format("<header><h1>{}</h1><span>{} perception · seed {} · {} · {} steps, {} unsafe, {} stops</span></header>\n",
                      htmlEscape(title), htmlEscape(m.perception.empty() ? "unknown" : m.perception), m.seed,
                      m.completed ? "completed" : "not completed", m.steps, m.unsafe_steps, m.stops);
  if (viewerAvailable()) {
    html += kBody;
  } else {
    html += "<p class=\"nogl\">This report was written by a footfall built without npm, so it has no 3D view; "
            "the figures are below.</p>\n";
  }
  if (options.embed_figures && !figures.empty()) {
    html += "<section id=\"figures\">\n";
    for (const auto& f : figures)
      html += fmt::format("<figure><img alt=\"{0}\" src=\"data:image/png;base64,{1}\"><figcaption>{0} ({2})</figcaption></figure>\n",
                          htmlEscape(f.title), base64(f.png.data(), f.png.size()), htmlEscape(f.name));
    html += "</section>\n";
  }
  html += "<script id=\"footfall-data\" type=\"application/json\">";
  html += scriptSafe(sceneJson(rec, figures, options).dump());
  html += "</script>\n";
#if FOOTFALL_REPORT_VIEWER
  html += "<script>";
  html += scriptSafe(std::string(detail::kViewerScript, std::strlen(detail::kViewerScript)));
  html += "</script>\n";
#endif
  html += "</body>\n</html>\n";
  return html;
}

void writeReportHtml(const io::RunRecord& rec, const std::filesystem::path& path, const ReportOptions& options) {
  const std::vector<Figure> figures = options.embed_figures ? renderFigures(rec) : std::vector<Figure>{};
  writeTextFileAtomic(path, reportHtml(rec, figures, options));
}

void writeReport(const io::RunRecord& rec, const std::filesystem::path& dir, const ReportOptions& options,
                 const FigureOptions& figure_options) {
  const std::vector<Figure> figures = writeFigures(rec, dir / "figures", figure_options);
  writeTextFileAtomic(dir / "report.html", reportHtml(rec, figures, options));
}

}  // namespace footfall::report
