#include "footfall/report/figures.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "footfall/core/error.hpp"
#include "footfall/core/profiler.hpp"
#include "footfall/eval/map_error.hpp"
#include "plot.hpp"

namespace footfall::report {
namespace {

using plot::Align;
using plot::Axes;
using plot::Canvas;
using plot::Rgb;

constexpr double kSoleLength_m = 0.25;
constexpr double kSoleWidth_m = 0.15;
const Rgb kLeftColor{0.17, 0.48, 1.0};
const Rgb kRightColor{1.0, 0.62, 0.11};
const Rgb kUnsafeColor{1.0, 0.09, 0.27};
const Rgb kRegionColor{0.0, 0.55, 0.38};

std::string mm(double metres) { return fmt::format("{:.1f} mm", metres * 1000.0); }

// Axes that show the heightmap's xy extent with equal scale in both directions.
Axes mapAxes(const GridGeometry& g, double left, double top, double width, double height) {
  const double sx = width / (g.xMax() - g.xMin());
  const double sy = height / (g.yMax() - g.yMin());
  const double s = std::min(sx, sy);
  const double w = s * (g.xMax() - g.xMin());
  const double h = s * (g.yMax() - g.yMin());
  return Axes{left + (width - w) / 2, top + (height - h) / 2, w, h, g.xMin(), g.xMax(), g.yMin(), g.yMax()};
}

// A layer as an RGBA image, top image row = largest y (so +y points up on the page).
std::vector<std::uint8_t> layerImage(const GridLayer& layer, const auto& colorOf, double alpha = 1.0) {
  const int rows = static_cast<int>(layer.rows());
  const int cols = static_cast<int>(layer.cols());
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(rows) * cols * 4);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      std::uint8_t* p = &rgba[(static_cast<std::size_t>(rows - 1 - r) * cols + c) * 4];
      const float v = layer(r, c);
      Rgb color{0.82, 0.82, 0.82};  // unknown
      if (std::isfinite(v)) color = colorOf(v);
      for (int k = 0; k < 3; ++k) p[k] = static_cast<std::uint8_t>(std::lround(std::clamp(color[k], 0.0, 1.0) * 255));
      p[3] = static_cast<std::uint8_t>(std::lround(alpha * 255));
    }
  return rgba;
}

void drawLayer(Canvas& canvas, const Axes& ax, const GridLayer& layer, const auto& colorOf, double alpha = 1.0) {
  canvas.image(layerImage(layer, colorOf, alpha), static_cast<int>(layer.cols()), static_cast<int>(layer.rows()), ax.left,
               ax.top, ax.width, ax.height);
}

void drawRegions(Canvas& canvas, const Axes& ax, const RegionSet& regions, const Rgb& color, double line_px) {
  cairo_t* cr = canvas.cr();
  canvas.color(color);
  cairo_set_line_width(cr, line_px);
  for (const auto& region : regions.regions) {
    const auto& v = region.polygon.vertices();
    if (v.size() < 3) continue;
    cairo_move_to(cr, ax.px(v[0].x()), ax.py(v[0].y()));
    for (std::size_t i = 1; i < v.size(); ++i) cairo_line_to(cr, ax.px(v[i].x()), ax.py(v[i].y()));
    cairo_close_path(cr);
    cairo_stroke(cr);
  }
}

void title(Canvas& canvas, const std::string& s) { canvas.text(canvas.width() / 2.0, 30, s, 18, Align::Center, true); }

eval::GridMask errorMask(const Heightmap& map, const RegionSet& regions, std::string& description) {
  description = regions.regions.empty() ? "over the whole map (no safe regions)" : "inside the safe regions";
  return eval::mapErrorMask(map.geometry, regions);
}

Figure differenceMap(const io::RunRecord& rec, const Heightmap& map, const Heightmap& truth, const std::string& source,
                     const std::string& name, const FigureOptions& o) {
  Canvas canvas(o.width_px, o.height_px);
  const GridLayer diff = eval::heightDifference(map, truth);
  const eval::HeightErrorStats all = eval::summarizeErrors(eval::heightErrors(map, truth));
  title(canvas, fmt::format("{} heightmap minus ground truth", source));
  const Axes ax = mapAxes(map.geometry, 90, 60, o.width_px - 130, o.height_px - 190);
  const double range = o.error_range_m;
  drawLayer(canvas, ax, diff, [range](float e) { return plot::errorColor(0.5 + e / (2 * range)); });
  drawRegions(canvas, ax, rec.regions, {0.15, 0.15, 0.15}, 1.0);
  ax.draw(canvas, "x (m)", "y (m)", "{:.1f}", "{:.1f}", false);
  const double bar_w = std::min(420.0, o.width_px * 0.5);
  canvas.colorBar((o.width_px - bar_w) / 2, o.height_px - 62, bar_w, 14, plot::errorColor,
                  fmt::format("-{:g} cm", range * 100), "0", fmt::format("+{:g} cm", range * 100),
                  "height error (map - ground truth); grey = unknown; outlines = safe regions");
  Figure f;
  f.name = name;
  f.title = fmt::format("{} heightmap minus ground truth", source);
  f.values = {{"source", source}, {"mean_m", all.mean_m}, {"std_m", all.std_m}, {"cells", all.cells}, {"mask", "all cells"}};
  f.png = canvas.png();
  return f;
}

Figure histogram(const io::RunRecord& rec, const Heightmap& map, const Heightmap& truth, const std::string& source,
                 const std::string& name, const FigureOptions& o) {
  std::string mask_description;
  const eval::GridMask mask = errorMask(map, rec.regions, mask_description);
  const std::vector<double> errors = eval::heightErrors(map, truth, &mask);
  const eval::HeightErrorStats s = eval::summarizeErrors(errors);

  const int bins = std::max(4, o.histogram_bins);
  const double range = o.histogram_range_m;
  std::vector<double> counts(static_cast<std::size_t>(bins), 0.0);
  for (double e : errors) {
    const int b = std::clamp(static_cast<int>(std::floor((e + range) / (2 * range) * bins)), 0, bins - 1);
    counts[static_cast<std::size_t>(b)] += 1.0;
  }
  // Fraction of cells per bin, so that runs of different size compare.
  const double n = std::max<double>(1.0, static_cast<double>(errors.size()));
  double peak = 0.0;
  for (double& c : counts) peak = std::max(peak, c /= n);

  Canvas canvas(o.width_px, o.height_px);
  title(canvas, fmt::format("{} height error {}", source, mask_description));
  const Axes ax{100, 60, o.width_px - 140.0, o.height_px - 150.0, -range * 1000, range * 1000, 0.0, std::max(peak * 1.15, 1e-3)};
  cairo_t* cr = canvas.cr();
  for (int b = 0; b < bins; ++b) {
    const double lo = (-range + 2 * range * b / bins) * 1000;
    const double hi = (-range + 2 * range * (b + 1) / bins) * 1000;
    const double v = counts[static_cast<std::size_t>(b)];
    canvas.color(plot::errorColor(0.5 + (lo + hi) / 2 / 1000 / (2 * range)));
    cairo_rectangle(cr, ax.px(lo), ax.py(v), ax.px(hi) - ax.px(lo), ax.py(0) - ax.py(v));
    cairo_fill_preserve(cr);
    canvas.color({0.3, 0.3, 0.3});
    cairo_set_line_width(cr, 0.6);
    cairo_stroke(cr);
  }
  ax.draw(canvas, "height error, map - ground truth (mm)", "fraction of cells", "{:g}", "{:.3f}");
  const std::string summary = fmt::format("mean = {}, std = {}", mm(s.mean_m), mm(s.std_m));
  if (!errors.empty()) {
    canvas.color({0, 0, 0});
    cairo_set_line_width(cr, 1.5);
    const double dashes[] = {6.0, 4.0};
    cairo_set_dash(cr, dashes, 2, 0);
    cairo_move_to(cr, ax.px(std::clamp(s.mean_m * 1000, ax.x0, ax.x1)), ax.top);
    cairo_line_to(cr, ax.px(std::clamp(s.mean_m * 1000, ax.x0, ax.x1)), ax.top + ax.height);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
  }
  canvas.text(ax.left + 14, ax.top + 24, summary, 16, Align::Left, true);
  canvas.text(ax.left + 14, ax.top + 46, fmt::format("p95 |error| = {}, n = {} cells", mm(s.p95_abs_m), s.cells), 14);

  Figure f;
  f.name = name;
  f.title = fmt::format("{} height error histogram", source);
  f.values = {{"source", source},   {"mean_m", s.mean_m}, {"std_m", s.std_m}, {"p95_abs_m", s.p95_abs_m},
              {"cells", s.cells},   {"mask", mask_description}, {"printed", summary}};
  f.png = canvas.png();
  return f;
}

std::map<std::string, io::LatencySummary> stageLatencies(const io::RunRecord& rec) {
  if (!rec.metrics.stage_ms.empty()) return rec.metrics.stage_ms;
  std::map<std::string, std::vector<double>> samples;
  for (const auto& r : rec.replans)
    for (const auto& [stage, ms] : r.stage_ms) samples[stage].push_back(ms);
  std::map<std::string, io::LatencySummary> out;
  for (const auto& [stage, v] : samples) {
    const StageStats s = computeStats(v);
    out[stage] = {s.p50_ms, s.p95_ms, s.max_ms};
  }
  return out;
}

Figure stageBars(const std::map<std::string, io::LatencySummary>& stages, const FigureOptions& o) {
  Canvas canvas(o.width_px, o.height_px);
  title(canvas, "Per-stage latency (p50 bars, p95 whiskers)");
  double top = 0.0;
  for (const auto& [name, l] : stages) top = std::max({top, l.p50_ms, l.p95_ms});
  const int n = static_cast<int>(stages.size());
  const Axes ax{100, 60, o.width_px - 140.0, o.height_px - 150.0, 0.0, static_cast<double>(n), 0.0, std::max(top * 1.2, 1e-3)};
  cairo_t* cr = canvas.cr();
  ax.draw(canvas, "", "milliseconds", "", "{:g}");
  Json values = Json::object();
  int i = 0;
  for (const auto& [name, l] : stages) {
    const double x0 = ax.px(i + 0.2), x1 = ax.px(i + 0.8);
    canvas.color({0.30, 0.50, 0.75});
    cairo_rectangle(cr, x0, ax.py(l.p50_ms), x1 - x0, ax.py(0) - ax.py(l.p50_ms));
    cairo_fill(cr);
    canvas.color({0, 0, 0});
    cairo_set_line_width(cr, 2.0);
    const double xc = (x0 + x1) / 2;
    cairo_move_to(cr, xc, ax.py(l.p50_ms));
    cairo_line_to(cr, xc, ax.py(l.p95_ms));
    cairo_move_to(cr, xc - 12, ax.py(l.p95_ms));
    cairo_line_to(cr, xc + 12, ax.py(l.p95_ms));
    cairo_stroke(cr);
    canvas.text(xc, ax.top + ax.height + 20, name, 14, Align::Center);
    canvas.text(xc, ax.py(l.p95_ms) - 8, fmt::format("p50 {:.1f} / p95 {:.1f}", l.p50_ms, l.p95_ms), 12, Align::Center);
    values[name] = {{"p50_ms", l.p50_ms}, {"p95_ms", l.p95_ms}};
    ++i;
  }
  Figure f;
  f.name = "stage_latency.png";
  f.title = "Per-stage latency";
  f.values = values;
  f.png = canvas.png();
  return f;
}

Figure latencyCdf(const io::RunRecord& rec, const FigureOptions& o) {
  std::vector<double> v;
  for (const auto& r : rec.replans) v.push_back(r.latency_ms);
  std::sort(v.begin(), v.end());
  const double p50 = percentile(v, 0.5), p95 = percentile(v, 0.95);
  Canvas canvas(o.width_px, o.height_px);
  title(canvas, fmt::format("Liftoff to validated plan: {} replannings", v.size()));
  const double x_max = std::max(v.back() * 1.1, 1e-3);
  const Axes ax{100, 60, o.width_px - 140.0, o.height_px - 150.0, 0.0, x_max, 0.0, 1.0};
  ax.draw(canvas, "latency (ms)", "fraction of replannings", "{:g}", "{:.1f}");
  cairo_t* cr = canvas.cr();
  canvas.color({0.30, 0.50, 0.75});
  cairo_set_line_width(cr, 2.5);
  cairo_move_to(cr, ax.px(0), ax.py(0));
  const double n = static_cast<double>(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    cairo_line_to(cr, ax.px(v[i]), ax.py(i / n));
    cairo_line_to(cr, ax.px(v[i]), ax.py((i + 1) / n));
  }
  cairo_line_to(cr, ax.px(x_max), ax.py(1.0));
  cairo_stroke(cr);
  const double dashes[] = {6.0, 4.0};
  for (auto [q, value] : {std::pair{0.5, p50}, std::pair{0.95, p95}}) {
    canvas.color({0.4, 0.4, 0.4});
    cairo_set_line_width(cr, 1.2);
    cairo_set_dash(cr, dashes, 2, 0);
    cairo_move_to(cr, ax.px(value), ax.py(0));
    cairo_line_to(cr, ax.px(value), ax.py(q));
    cairo_line_to(cr, ax.px(0), ax.py(q));
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
    canvas.color({0, 0, 0});
    canvas.text(ax.px(value) + 6, ax.py(q) - 6, fmt::format("p{:g} = {:.1f} ms", q * 100, value), 13);
  }
  Figure f;
  f.name = "latency_cdf.png";
  f.title = "Liftoff to plan latency CDF";
  f.values = {{"count", v.size()}, {"p50_ms", p50}, {"p95_ms", p95}, {"max_ms", v.back()}};
  f.png = canvas.png();
  return f;
}

void drawSole(Canvas& canvas, const Axes& ax, const Footstep& s, const Rgb& color, bool unsafe) {
  cairo_t* cr = canvas.cr();
  const double c = std::cos(s.yaw_rad), sn = std::sin(s.yaw_rad);
  const double hx = kSoleLength_m / 2, hy = kSoleWidth_m / 2;
  const double corners[4][2] = {{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}};
  for (int k = 0; k < 4; ++k) {
    const double x = s.position.x() + c * corners[k][0] - sn * corners[k][1];
    const double y = s.position.y() + sn * corners[k][0] + c * corners[k][1];
    if (k == 0) cairo_move_to(cr, ax.px(x), ax.py(y));
    else cairo_line_to(cr, ax.px(x), ax.py(y));
  }
  cairo_close_path(cr);
  canvas.color(color, 0.55);
  cairo_fill_preserve(cr);
  canvas.color(unsafe ? kUnsafeColor : Rgb{0.1, 0.1, 0.1});
  cairo_set_line_width(cr, unsafe ? 2.5 : 1.0);
  cairo_stroke(cr);
  if (unsafe) {
    const double r = 0.09;
    cairo_move_to(cr, ax.px(s.position.x() - r), ax.py(s.position.y() - r));
    cairo_line_to(cr, ax.px(s.position.x() + r), ax.py(s.position.y() + r));
    cairo_move_to(cr, ax.px(s.position.x() - r), ax.py(s.position.y() + r));
    cairo_line_to(cr, ax.px(s.position.x() + r), ax.py(s.position.y() - r));
    cairo_stroke(cr);
  }
}

Figure topDown(const io::RunRecord& rec, const FigureOptions& o) {
  const Heightmap& map = rec.heightmap;
  Canvas canvas(o.width_px, o.height_px);
  title(canvas, "Top view: heightmap, safe regions and executed footsteps");
  const Axes ax = mapAxes(map.geometry, 90, 60, o.width_px - 130, o.height_px - 190);
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (Eigen::Index i = 0; i < map.height.size(); ++i)
    if (std::isfinite(map.height.data()[i])) lo = std::min(lo, map.height.data()[i]), hi = std::max(hi, map.height.data()[i]);
  if (!(hi > lo)) lo = 0.0f, hi = std::max(lo + 0.01f, hi);
  const double span = hi - lo;
  drawLayer(canvas, ax, map.height, [lo, span](float h) { return plot::heightColor((h - lo) / span); });
  drawRegions(canvas, ax, rec.regions, {1.0, 1.0, 1.0}, 2.0);
  if (rec.trajectory.size() > 1) {
    cairo_t* cr = canvas.cr();
    canvas.color({0.95, 0.95, 0.95});
    cairo_set_line_width(cr, 1.5);
    for (std::size_t i = 0; i < rec.trajectory.size(); ++i) {
      const Eigen::Vector3d p = rec.trajectory[i].T_world_body.translation();
      if (i == 0) cairo_move_to(cr, ax.px(p.x()), ax.py(p.y()));
      else cairo_line_to(cr, ax.px(p.x()), ax.py(p.y()));
    }
    cairo_stroke(cr);
  }
  int unsafe = 0;
  for (const auto& s : rec.steps) {
    drawSole(canvas, ax, s.step, s.step.side == Side::Left ? kLeftColor : kRightColor, !s.safety.safe);
    unsafe += s.safety.safe ? 0 : 1;
  }
  ax.draw(canvas, "x (m)", "y (m)", "{:.1f}", "{:.1f}", false);
  const double bar_w = std::min(360.0, o.width_px * 0.4);
  canvas.colorBar(90, o.height_px - 62, bar_w, 14, plot::heightColor, fmt::format("{:.2f} m", lo), "",
                  fmt::format("{:.2f} m", hi), "height");
  // Footstep legend.
  const double lx = o.width_px - 330.0, ly = o.height_px - 62.0;
  const std::pair<Rgb, std::string> legend[] = {{kLeftColor, "left"}, {kRightColor, "right"}, {kUnsafeColor, "unsafe"}};
  for (int k = 0; k < 3; ++k) {
    canvas.color(legend[k].first);
    cairo_rectangle(canvas.cr(), lx + 100 * k, ly, 22, 14);
    cairo_fill(canvas.cr());
    canvas.color({0, 0, 0});
    canvas.text(lx + 100 * k + 28, ly + 12, legend[k].second, 13);
  }
  canvas.text(lx, ly + 34, "white outlines: safe regions", 13);
  Figure f;
  f.name = "topdown_overlay.png";
  f.title = "Top view of regions and footsteps";
  f.values = {{"steps", rec.steps.size()}, {"unsafe_steps", unsafe}, {"regions", rec.regions.regions.size()}};
  f.png = canvas.png();
  return f;
}

}  // namespace

std::vector<Figure> renderFigures(const io::RunRecord& rec, const FigureOptions& o) {
  if (o.error_range_m <= 0 || o.histogram_range_m <= 0)
    fail(ErrorCategory::Input, "figure error ranges must be positive (got {} and {})", o.error_range_m, o.histogram_range_m);
  rec.heightmap.validate();
  std::vector<Figure> figures;
  const std::string source = rec.metrics.perception.empty() ? std::string("perception") : rec.metrics.perception;
  if (rec.ground_truth) {
    figures.push_back(differenceMap(rec, rec.heightmap, *rec.ground_truth, source, "map_error_" + source + ".png", o));
    // A LIDAR walk's own map is already the first pair of figures.
    const bool lidar_beside = rec.lidar && source != "lidar";
    if (lidar_beside) figures.push_back(differenceMap(rec, *rec.lidar, *rec.ground_truth, "lidar", "map_error_lidar.png", o));
    figures.push_back(histogram(rec, rec.heightmap, *rec.ground_truth, source, "height_error_histogram_" + source + ".png", o));
    if (lidar_beside)
      figures.push_back(histogram(rec, *rec.lidar, *rec.ground_truth, "lidar", "height_error_histogram_lidar.png", o));
  }
  const auto stages = stageLatencies(rec);
  if (!stages.empty()) figures.push_back(stageBars(stages, o));
  if (!rec.replans.empty()) figures.push_back(latencyCdf(rec, o));
  figures.push_back(topDown(rec, o));
  return figures;
}

std::vector<Figure> writeFigures(const io::RunRecord& rec, const std::filesystem::path& dir, const FigureOptions& o) {
  std::vector<Figure> figures = renderFigures(rec, o);
  Json index = Json::array();
  for (const auto& f : figures) {
    writeTextFileAtomic(dir / f.name, std::string(f.png.begin(), f.png.end()));
    index.push_back({{"file", f.name}, {"title", f.title}, {"values", f.values}});
  }
  writeJsonFile(dir / "figures.json", {{"format", "footfall-figures"}, {"version", 1}, {"figures", index}});
  return figures;
}

}  // namespace footfall::report
