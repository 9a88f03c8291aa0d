#include "plot.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "footfall/core/error.hpp"

namespace footfall::report::plot {
namespace {

using Stop = std::pair<double, Rgb>;

Rgb interpolate(const std::vector<Stop>& stops, double t) {
  const double u = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0);
  for (std::size_t i = 1; i < stops.size(); ++i)
    if (u <= stops[i].first) {
      const auto& [t0, c0] = stops[i - 1];
      const auto& [t1, c1] = stops[i];
      const double w = (u - t0) / (t1 - t0);
      return {c0[0] + w * (c1[0] - c0[0]), c0[1] + w * (c1[1] - c0[1]), c0[2] + w * (c1[2] - c0[2])};
    }
  return stops.back().second;
}

const std::vector<Stop> kHeightStops = {{0.0, {0.267, 0.005, 0.329}},
                                        {0.25, {0.229, 0.322, 0.546}},
                                        {0.5, {0.128, 0.567, 0.551}},
                                        {0.75, {0.369, 0.789, 0.383}},
                                        {1.0, {0.993, 0.906, 0.144}}};
const std::vector<Stop> kErrorStops = {{0.0, {0.02, 0.19, 0.58}},
                                       {0.25, {0.26, 0.58, 0.76}},
                                       {0.5, {0.97, 0.97, 0.97}},
                                       {0.75, {0.84, 0.38, 0.30}},
                                       {1.0, {0.40, 0.0, 0.05}}};

cairo_status_t appendBytes(void* closure, const unsigned char* data, unsigned int length) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(closure);
  out->insert(out->end(), data, data + length);
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

Rgb heightColor(double t) { return interpolate(kHeightStops, t); }
Rgb errorColor(double t) { return interpolate(kErrorStops, t); }

Canvas::Canvas(int width_px, int height_px) : width_(width_px), height_(height_px) {
  if (width_px < 16 || height_px < 16 || width_px > 8192 || height_px > 8192)
    fail(ErrorCategory::Input, "figure size {}x{} px is outside 16..8192", width_px, height_px);
  surface_ = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width_px, height_px);
  cr_ = cairo_create(surface_);
  if (cairo_status(cr_) != CAIRO_STATUS_SUCCESS) {
    cairo_destroy(cr_);
    cairo_surface_destroy(surface_);
    fail(ErrorCategory::Internal, "cairo could not create a {}x{} canvas", width_px, height_px);
  }
  cairo_set_source_rgb(cr_, 1, 1, 1);
  cairo_paint(cr_);
}

Canvas::~Canvas() {
  cairo_destroy(cr_);
  cairo_surface_destroy(surface_);
}

void Canvas::color(const Rgb& c, double alpha) { cairo_set_source_rgba(cr_, c[0], c[1], c[2], alpha); }

void Canvas::text(double x, double y, const std::string& s, double size_px, Align align, bool bold) {
  cairo_select_font_face(cr_, "sans-serif", CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr_, size_px);
  cairo_text_extents_t e;
  cairo_text_extents(cr_, s.c_str(), &e);
  double dx = -e.x_bearing;
  if (align == Align::Center) dx = -e.x_bearing - e.width / 2;
  if (align == Align::Right) dx = -e.x_bearing - e.width;
  cairo_move_to(cr_, x + dx, y);
  cairo_show_text(cr_, s.c_str());
}

void Canvas::verticalText(double x, double y, const std::string& s, double size_px) {
  cairo_save(cr_);
  cairo_translate(cr_, x, y);
  cairo_rotate(cr_, -M_PI / 2);
  text(0, 0, s, size_px, Align::Center);
  cairo_restore(cr_);
}

void Canvas::image(const std::vector<std::uint8_t>& rgba, int cols, int rows, double x, double y, double w, double h) {
  if (cols <= 0 || rows <= 0 || rgba.size() != static_cast<std::size_t>(cols) * rows * 4)
    fail(ErrorCategory::Internal, "figure image buffer does not match {}x{}", cols, rows);
  cairo_surface_t* img = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, cols, rows);
  cairo_surface_flush(img);
  unsigned char* data = cairo_image_surface_get_data(img);
  const int stride = cairo_image_surface_get_stride(img);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const std::uint8_t* p = &rgba[(static_cast<std::size_t>(r) * cols + c) * 4];
      // Cairo wants premultiplied native-endian ARGB.
      const unsigned a = p[3];
      auto* out = reinterpret_cast<std::uint32_t*>(data + r * stride) + c;
      *out = (a << 24) | ((p[0] * a / 255) << 16) | ((p[1] * a / 255) << 8) | (p[2] * a / 255);
    }
  cairo_surface_mark_dirty(img);
  cairo_save(cr_);
  cairo_translate(cr_, x, y);
  cairo_scale(cr_, w / cols, h / rows);
  cairo_set_source_surface(cr_, img, 0, 0);
  cairo_pattern_set_filter(cairo_get_source(cr_), CAIRO_FILTER_NEAREST);
  cairo_paint(cr_);
  cairo_restore(cr_);
  cairo_surface_destroy(img);
}

void Canvas::colorBar(double x, double y, double w, double h, Rgb (*colormap)(double), const std::string& lo,
                      const std::string& mid, const std::string& hi, const std::string& title) {
  const int n = 256;
  for (int i = 0; i < n; ++i) {
    color(colormap((i + 0.5) / n));
    cairo_rectangle(cr_, x + w * i / n, y, w / n + 0.6, h);
    cairo_fill(cr_);
  }
  color({0, 0, 0});
  cairo_set_line_width(cr_, 1.0);
  cairo_rectangle(cr_, x, y, w, h);
  cairo_stroke(cr_);
  text(x, y + h + 16, lo, 13, Align::Left);
  if (!mid.empty()) text(x + w / 2, y + h + 16, mid, 13, Align::Center);
  text(x + w, y + h + 16, hi, 13, Align::Right);
  if (!title.empty()) text(x + w / 2, y - 6, title, 13, Align::Center);
}

std::vector<std::uint8_t> Canvas::png() const {
  cairo_surface_flush(surface_);
  std::vector<std::uint8_t> out;
  if (cairo_surface_write_to_png_stream(surface_, appendBytes, &out) != CAIRO_STATUS_SUCCESS)
    fail(ErrorCategory::Internal, "cairo could not encode the figure as PNG");
  return out;
}

std::vector<double> niceTicks(double lo, double hi, int count) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  const double raw = (hi - lo) / std::max(1, count);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  for (double t = std::ceil(lo / step - 1e-9) * step; t <= hi + 1e-9 * step; t += step)
    ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  return ticks;
}

void Axes::draw(Canvas& canvas, const std::string& x_label, const std::string& y_label, const char* x_format,
                const char* y_format, bool grid) const {
  cairo_t* cr = canvas.cr();
  cairo_set_line_width(cr, 1.0);
  for (double t : niceTicks(x0, x1)) {
    const double x = px(t);
    if (grid) {
      canvas.color({0.88, 0.88, 0.88});
      cairo_move_to(cr, x, top);
      cairo_line_to(cr, x, top + height);
      cairo_stroke(cr);
    }
    canvas.color({0, 0, 0});
    cairo_move_to(cr, x, top + height);
    cairo_line_to(cr, x, top + height + 5);
    cairo_stroke(cr);
    canvas.text(x, top + height + 20, fmt::format(fmt::runtime(x_format), t), 13, Align::Center);
  }
  for (double t : niceTicks(y0, y1)) {
    const double y = py(t);
    if (grid) {
      canvas.color({0.88, 0.88, 0.88});
      cairo_move_to(cr, left, y);
      cairo_line_to(cr, left + width, y);
      cairo_stroke(cr);
    }
    canvas.color({0, 0, 0});
    cairo_move_to(cr, left - 5, y);
    cairo_line_to(cr, left, y);
    cairo_stroke(cr);
    canvas.text(left - 8, y + 4, fmt::format(fmt::runtime(y_format), t), 13, Align::Right);
  }
  canvas.color({0, 0, 0});
  cairo_rectangle(cr, left, top, width, height);
  cairo_stroke(cr);
  if (!x_label.empty()) canvas.text(left + width / 2, top + height + 42, x_label, 14, Align::Center);
  if (!y_label.empty()) canvas.verticalText(left - 58, top + height / 2, y_label, 14);
}

}  // namespace footfall::report::plot
