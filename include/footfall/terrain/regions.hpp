#pragma once
// Convex regions inside a planar segment and their foot shrinkage in (x, y, yaw).
//
// The paper's code lineage took the convex hull of each planar cluster, which lets a foot hang
// over the notch of an L-shaped segment or into a crack. Here every region lies inside the union
// of the segment's cells: large inscribed rectangles along the segment's dominant direction are
// chosen greedily by the foot-centre area they add, then each is inflated IRIS-style
// (Deits & Tedrake 2014: separating lines against the cells outside the segment, ordered by
// distance in the metric of the rectangle's inscribed ellipse) while it keeps the rectangle.

#include <functional>
#include <vector>

#include <Eigen/Core>

#include "footfall/core/heightmap.hpp"
#include "footfall/core/polygon.hpp"

namespace footfall::terrain {

/// Cells of one segment on a window of the heightmap grid. The window has at least one cell of
/// margin outside the segment on every side; cell (r, c) of the mask is grid cell
/// (row0 + r, col0 + c) (which may lie outside the heightmap: such cells are never inside).
struct CellMask {
  GridGeometry grid;  ///< the full heightmap grid (origin, resolution)
  int row0 = 0, col0 = 0, rows = 0, cols = 0;
  std::vector<unsigned char> inside;  ///< rows x cols, row-major

  /// Window around the given grid cells (row, col) with a one-cell margin.
  static CellMask fromCells(const GridGeometry& grid, const std::vector<Eigen::Vector2i>& cells);
  bool at(int r, int c) const {
    return r >= 0 && c >= 0 && r < rows && c < cols && inside[static_cast<std::size_t>(r) * cols + c] != 0;
  }
  /// xy of the min corner of mask cell (r, c).
  Eigen::Vector2d cellCorner(int r, int c) const;
  int count() const;
  /// Outer corners of each row's first and last inside cell (the cell union's hull equals their hull).
  std::vector<Eigen::Vector2d> cornerPoints() const;
};

/// Calls f(row, col) (grid indices) for every cell of `mask` whose centre `poly` contains
/// (Halfspaces2::contains, tolerance 1e-12), row by row in column order. The polygon is convex,
/// so in each row the cells it contains are one run: it is found by bisection from the middle
/// of the row's chord, a few containment tests per row instead of one per cell of the bounding
/// box.
void forEachCellInside(const CellMask& mask, const ConvexPolygon2& poly, const std::function<void(int, int)>& f);

/// Morphological opening of the mask by a (2 k + 1)^2 square (separable erosion, then
/// dilation): removes tongues and fringes narrower than 2 k + 1 cells, keeps every union of
/// such squares (a rectangle's corners included).
CellMask opened(const CellMask& mask, int k);

/// Orientation of the minimum-area rectangle around the segment's bulk (the mask opened by a
/// 5 x 5 square, so thin tongues do not turn it), folded into
/// heading +- pi/4 (a rectangle's direction is defined up to quarter turns).
double dominantDirection(const CellMask& mask, double heading_rad);

/// Largest half extents, along the axes of a frame at `axis_yaw_rad`, of the foot swept over
/// the yaw interval [yaw_min, yaw_max] (for scoring rectangles; exact for a convex foot).
Eigen::Vector2d sweptFootExtents(const ConvexPolygon2& foot, double axis_yaw_rad, double yaw_min_rad, double yaw_max_rad);

struct InnerRegionOptions {
  int max_regions = 6;
  double min_new_coverage = 0.15;      ///< a further region adds this fraction of its own foot-centre area...
  double min_new_area_m2 = 0.0;        ///< ...or at least this much new foot-centre area (0: off)
  double direction_rad = 0.0;          ///< rectangle orientation (the dominant direction)
  Eigen::Vector2d foot_half_extents;   ///< swept foot half extents along the rectangle axes
};

/// Convex polygons inside the cell union of `mask` that together cover the segment's
/// foot-centre area (largest first). Each contains its seed rectangle.
std::vector<ConvexPolygon2> innerConvexRegions(const CellMask& mask, const InnerRegionOptions& options);

/// The convex hull of the segment's cells (the paper's region shape; the comparison baseline).
ConvexPolygon2 convexHullRegion(const CellMask& mask);

/// Foot shrinkage (DESIGN.md §3): half-spaces A [x y yaw]^T <= b such that the foot (given in
/// its own frame, centred at its reference point) turned by yaw and placed at (x, y) lies inside
/// `region` for every yaw in [yaw_min, yaw_max]. One row per polygon edge, a_i.p + d_i yaw <= e_i,
/// with c_i + d_i yaw an exact upper bound of the foot's support function over the interval, plus
/// the two yaw bounds.
struct FootHalfspaces {
  Eigen::Matrix<double, Eigen::Dynamic, 3> A;
  Eigen::VectorXd b;
};
FootHalfspaces shrinkForFoot(const ConvexPolygon2& region, const ConvexPolygon2& foot, double yaw_min_rad, double yaw_max_rad);

/// Foot-centre polygon of the half-spaces at one yaw (empty when no centre fits).
ConvexPolygon2 footCentreSet(const FootHalfspaces& h, double yaw_rad);

}  // namespace footfall::terrain
