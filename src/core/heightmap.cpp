#include "footfall/core/heightmap.hpp"

#include <cmath>
#include <limits>

#include "footfall/core/error.hpp"

namespace footfall {
namespace {
constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();
}

GridGeometry GridGeometry::covering(double x_min, double x_max, double y_min, double y_max, double resolution_m) {
  if (!(resolution_m > 0) || !std::isfinite(resolution_m))
    fail(ErrorCategory::Input, "grid resolution must be positive, got {}", resolution_m);
  if (!(x_max > x_min) || !(y_max > y_min))
    fail(ErrorCategory::Input, "grid extent must be non-empty, got x [{}, {}] y [{}, {}]", x_min, x_max, y_min, y_max);
  GridGeometry g;
  g.resolution_m = resolution_m;
  g.origin = Eigen::Vector2d(std::floor(x_min / resolution_m) * resolution_m, std::floor(y_min / resolution_m) * resolution_m);
  g.cols = static_cast<int>(std::ceil((x_max - g.origin.x()) / resolution_m - 1e-9));
  g.rows = static_cast<int>(std::ceil((y_max - g.origin.y()) / resolution_m - 1e-9));
  g.validate();
  return g;
}

Eigen::Vector2d GridGeometry::cellCenter(int row, int col) const {
  return origin + Eigen::Vector2d((col + 0.5) * resolution_m, (row + 0.5) * resolution_m);
}

std::optional<Eigen::Vector2i> GridGeometry::cellAt(double x, double y) const {
  if (!std::isfinite(x) || !std::isfinite(y)) return std::nullopt;
  const double fc = std::floor((x - origin.x()) / resolution_m);
  const double fr = std::floor((y - origin.y()) / resolution_m);
  if (fc < 0 || fr < 0 || fc >= cols || fr >= rows) return std::nullopt;
  return Eigen::Vector2i(static_cast<int>(fr), static_cast<int>(fc));
}

void GridGeometry::validate() const {
  if (!(resolution_m > 0) || !std::isfinite(resolution_m))
    fail(ErrorCategory::Input, "grid resolution must be positive, got {}", resolution_m);
  if (rows <= 0 || cols <= 0) fail(ErrorCategory::Input, "grid must have cells, got {} x {}", rows, cols);
  if (static_cast<long long>(rows) * cols > 400'000'000LL)
    fail(ErrorCategory::Input, "grid of {} x {} cells is too large", rows, cols);
  if (!origin.allFinite()) fail(ErrorCategory::Input, "grid origin must be finite");
}

Heightmap Heightmap::allocate(const GridGeometry& geometry, std::string frame) {
  geometry.validate();
  Heightmap h;
  h.geometry = geometry;
  h.frame = std::move(frame);
  const int r = geometry.rows, c = geometry.cols;
  h.height = GridLayer::Constant(r, c, kNaNf);
  h.variance = GridLayer::Constant(r, c, kNaNf);
  h.observations = GridCountLayer::Zero(r, c);
  h.normal_x = GridLayer::Constant(r, c, kNaNf);
  h.normal_y = GridLayer::Constant(r, c, kNaNf);
  h.normal_z = GridLayer::Constant(r, c, kNaNf);
  return h;
}

bool Heightmap::known(int row, int col) const { return geometry.inside(row, col) && std::isfinite(height(row, col)); }

std::optional<double> Heightmap::heightAt(double x, double y) const {
  const auto cell = geometry.cellAt(x, y);
  if (!cell || !known(cell->x(), cell->y())) return std::nullopt;
  return height((*cell).x(), (*cell).y());
}

std::optional<double> Heightmap::interpolatedHeightAt(double x, double y) const {
  const double fc = (x - geometry.origin.x()) / geometry.resolution_m - 0.5;
  const double fr = (y - geometry.origin.y()) / geometry.resolution_m - 0.5;
  if (!std::isfinite(fc) || !std::isfinite(fr)) return std::nullopt;
  const int c0 = static_cast<int>(std::floor(fc)), r0 = static_cast<int>(std::floor(fr));
  if (!known(r0, c0) || !known(r0, c0 + 1) || !known(r0 + 1, c0) || !known(r0 + 1, c0 + 1)) return std::nullopt;
  const double tc = fc - c0, tr = fr - r0;
  const double top = height(r0, c0) * (1 - tc) + height(r0, c0 + 1) * tc;
  const double bottom = height(r0 + 1, c0) * (1 - tc) + height(r0 + 1, c0 + 1) * tc;
  return top * (1 - tr) + bottom * tr;
}

std::optional<Eigen::Vector3d> Heightmap::normalAt(int row, int col) const {
  if (!geometry.inside(row, col) || normal_z.size() == 0) return std::nullopt;
  const Eigen::Vector3d n(normal_x(row, col), normal_y(row, col), normal_z(row, col));
  if (!n.allFinite()) return std::nullopt;
  return n;
}

double Heightmap::coverage() const {
  if (height.size() == 0) return 0.0;
  return static_cast<double>(height.unaryExpr([](float v) { return std::isfinite(v) ? 1.0f : 0.0f; }).sum()) /
         static_cast<double>(height.size());
}

void Heightmap::validate() const {
  geometry.validate();
  auto check = [&](const char* name, Eigen::Index r, Eigen::Index c, bool optional) {
    if (optional && r == 0 && c == 0) return;
    if (r != geometry.rows || c != geometry.cols)
      fail(ErrorCategory::Input, "heightmap layer '{}' is {} x {}, the grid is {} x {}", name, r, c, geometry.rows, geometry.cols);
  };
  check("height", height.rows(), height.cols(), false);
  check("variance", variance.rows(), variance.cols(), true);
  check("observations", observations.rows(), observations.cols(), true);
  check("normal_x", normal_x.rows(), normal_x.cols(), true);
  check("normal_y", normal_y.rows(), normal_y.cols(), true);
  check("normal_z", normal_z.rows(), normal_z.cols(), true);
}

}  // namespace footfall
