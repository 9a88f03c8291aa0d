#include "footfall/eval/map_error.hpp"

#include <algorithm>
#include <cmath>

#include "footfall/core/error.hpp"
#include "footfall/core/profiler.hpp"

namespace footfall::eval {

GridMask regionMask(const GridGeometry& g, const RegionSet& regions) {
  GridMask mask = GridMask::Zero(g.rows, g.cols);
  for (const auto& region : regions.regions) {
    if (region.polygon.empty()) continue;
    // Only the cells under the polygon's bounding box can be inside it.
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (const auto& v : region.polygon.vertices()) {
      x0 = std::min(x0, v.x()), x1 = std::max(x1, v.x());
      y0 = std::min(y0, v.y()), y1 = std::max(y1, v.y());
    }
    const int c0 = std::max(0, static_cast<int>(std::floor((x0 - g.origin.x()) / g.resolution_m)));
    const int c1 = std::min(g.cols - 1, static_cast<int>(std::floor((x1 - g.origin.x()) / g.resolution_m)));
    const int r0 = std::max(0, static_cast<int>(std::floor((y0 - g.origin.y()) / g.resolution_m)));
    const int r1 = std::min(g.rows - 1, static_cast<int>(std::floor((y1 - g.origin.y()) / g.resolution_m)));
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c)
        if (!mask(r, c) && region.polygon.contains(g.cellCenter(r, c))) mask(r, c) = 1;
  }
  return mask;
}

GridMask mapErrorMask(const GridGeometry& geometry, const RegionSet& regions) {
  if (regions.regions.empty()) return GridMask::Ones(geometry.rows, geometry.cols);
  return regionMask(geometry, regions);
}

namespace {

// Ground-truth height at the centre of map cell (r, c); NaN when unknown or outside.
double truthAt(const Heightmap& map, const Heightmap& truth, bool same_grid, int r, int c) {
  if (same_grid) return truth.height(r, c);
  const Eigen::Vector2d p = map.geometry.cellCenter(r, c);
  const auto h = truth.heightAt(p.x(), p.y());
  return h ? *h : std::nan("");
}

void checkMask(const Heightmap& map, const GridMask* mask) {
  if (mask && (mask->rows() != map.geometry.rows || mask->cols() != map.geometry.cols))
    fail(ErrorCategory::Input, "height error mask is {}x{} but the map grid is {}x{}", mask->rows(), mask->cols(),
         map.geometry.rows, map.geometry.cols);
}

}  // namespace

GridLayer heightDifference(const Heightmap& map, const Heightmap& truth) {
  map.validate();
  truth.validate();
  const bool same = map.geometry == truth.geometry;
  GridLayer diff(map.geometry.rows, map.geometry.cols);
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c)
      diff(r, c) = static_cast<float>(map.height(r, c) - truthAt(map, truth, same, r, c));
  return diff;
}

std::vector<double> heightErrors(const Heightmap& map, const Heightmap& truth, const GridMask* mask) {
  map.validate();
  truth.validate();
  checkMask(map, mask);
  const bool same = map.geometry == truth.geometry;
  std::vector<double> errors;
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c) {
      if (mask && !(*mask)(r, c)) continue;
      const double e = map.height(r, c) - truthAt(map, truth, same, r, c);
      if (std::isfinite(e)) errors.push_back(e);
    }
  return errors;
}

HeightErrorStats summarizeErrors(const std::vector<double>& errors) {
  HeightErrorStats s;
  s.cells = errors.size();
  if (errors.empty()) return s;
  double sum = 0.0, sum_sq = 0.0;
  std::vector<double> abs_errors;
  abs_errors.reserve(errors.size());
  for (double e : errors) {
    sum += e;
    sum_sq += e * e;
    abs_errors.push_back(std::abs(e));
  }
  const double n = static_cast<double>(errors.size());
  s.mean_m = sum / n;
  double var = 0.0;
  for (double e : errors) var += (e - s.mean_m) * (e - s.mean_m);
  s.std_m = std::sqrt(var / n);
  s.rmse_m = std::sqrt(sum_sq / n);
  s.max_abs_m = *std::max_element(abs_errors.begin(), abs_errors.end());
  s.p95_abs_m = percentile(std::move(abs_errors), 0.95);
  return s;
}

HeightErrorStats heightErrorStats(const Heightmap& map, const Heightmap& truth, const GridMask* mask) {
  HeightErrorStats s = summarizeErrors(heightErrors(map, truth, mask));
  // Coverage: of the selected cells where the ground truth is known, how many the map knows.
  const bool same = map.geometry == truth.geometry;
  std::size_t truth_cells = 0;
  for (int r = 0; r < map.geometry.rows; ++r)
    for (int c = 0; c < map.geometry.cols; ++c) {
      if (mask && !(*mask)(r, c)) continue;
      if (std::isfinite(truthAt(map, truth, same, r, c))) ++truth_cells;
    }
  s.coverage = truth_cells ? static_cast<double>(s.cells) / static_cast<double>(truth_cells) : 0.0;
  return s;
}

}  // namespace footfall::eval
