#pragma once
// A minimal cairo plotting kit for the report figures: a canvas, axes with tick labels, colour
// maps and colour bars. Private to the report module.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <cairo.h>

namespace footfall::report::plot {

using Rgb = std::array<double, 3>;

/// Same stops as viewer/src/colors.js, so a colour means the same in the PNGs and the 3D view.
Rgb heightColor(double t);  ///< t in [0, 1], perceptually ordered (viridis-like)
Rgb errorColor(double t);   ///< t in [0, 1], 0.5 = zero error (blue - white - red)

enum class Align { Left, Center, Right };

class Canvas {
 public:
  Canvas(int width_px, int height_px);
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;
  ~Canvas();

  cairo_t* cr() const { return cr_; }
  int width() const { return width_; }
  int height() const { return height_; }

  void color(const Rgb& c, double alpha = 1.0);
  void text(double x, double y, const std::string& s, double size_px, Align align = Align::Left, bool bold = false);
  /// Text rotated by -90 deg (for y-axis labels), centred at (x, y).
  void verticalText(double x, double y, const std::string& s, double size_px);
  /// Draws an RGBA image (row-major, 4 bytes per pixel, top row first) scaled into the box.
  void image(const std::vector<std::uint8_t>& rgba, int cols, int rows, double x, double y, double w, double h);
  /// Horizontal colour bar with labelled ends (and centre label if given).
  void colorBar(double x, double y, double w, double h, Rgb (*colormap)(double), const std::string& lo,
                const std::string& mid, const std::string& hi, const std::string& title);

  std::vector<std::uint8_t> png() const;

 private:
  int width_, height_;
  cairo_surface_t* surface_;
  cairo_t* cr_;
};

/// A rectangle of the canvas with linear data -> pixel maps (y up).
struct Axes {
  double left, top, width, height;  ///< pixels
  double x0, x1, y0, y1;            ///< data range

  double px(double x) const { return left + (x - x0) / (x1 - x0) * width; }
  double py(double y) const { return top + height - (y - y0) / (y1 - y0) * height; }
  /// Frame, ticks, tick labels (format like "{:.2f}") and axis labels.
  void draw(Canvas& canvas, const std::string& x_label, const std::string& y_label, const char* x_format = "{:g}",
            const char* y_format = "{:g}", bool grid = true) const;
};

/// Up to about `count` round tick values covering [lo, hi].
std::vector<double> niceTicks(double lo, double hi, int count = 6);

}  // namespace footfall::report::plot
