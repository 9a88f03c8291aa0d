#pragma once
// Terrain heightmap: layers over one regular grid in the xy plane of a frame (normally the
// humanoid frame H:W, DESIGN.md §3). Cell (row r, col c) covers
//   x in origin.x + [c, c+1) * resolution,   y in origin.y + [r, r+1) * resolution,
// so rows run along +y and columns along +x. Layers are row-major float matrices (rows x cols)
// so they map 1:1 onto images; NaN marks unknown cells.

#include <optional>
#include <string>

#include <Eigen/Core>

namespace footfall {

using GridLayer = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using GridCountLayer = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct GridGeometry {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< xy of the min corner of cell (0, 0)
  double resolution_m = 0.01;
  int rows = 0;  ///< cells along y
  int cols = 0;  ///< cells along x

  /// Grid covering [x_min, x_max] x [y_min, y_max] (rounded outward to whole cells).
  static GridGeometry covering(double x_min, double x_max, double y_min, double y_max, double resolution_m);

  Eigen::Vector2d cellCenter(int row, int col) const;
  /// Cell containing (x, y); nullopt outside the grid. Returned as (row, col).
  std::optional<Eigen::Vector2i> cellAt(double x, double y) const;
  bool inside(int row, int col) const { return row >= 0 && col >= 0 && row < rows && col < cols; }
  double xMin() const { return origin.x(); }
  double yMin() const { return origin.y(); }
  double xMax() const { return origin.x() + cols * resolution_m; }
  double yMax() const { return origin.y() + rows * resolution_m; }
  void validate() const;
  bool operator==(const GridGeometry& other) const = default;
};

struct Heightmap {
  GridGeometry geometry;
  std::string frame = "humanoid";
  GridLayer height;        ///< metres, NaN = unknown
  GridLayer variance;      ///< height variance, m^2 (NaN = unknown)
  GridCountLayer observations;  ///< frames (or LIDAR returns) that observed the cell
  GridLayer normal_x, normal_y, normal_z;  ///< unit surface normal, NaN = not computed

  /// All layers allocated: height/variance/normals NaN, observations 0.
  static Heightmap allocate(const GridGeometry& geometry, std::string frame = "humanoid");

  bool known(int row, int col) const;
  /// Height of the cell containing (x, y); nullopt outside the grid or unknown.
  std::optional<double> heightAt(double x, double y) const;
  /// Bilinear interpolation between cell centres; nullopt if any of the four is unknown.
  std::optional<double> interpolatedHeightAt(double x, double y) const;
  std::optional<Eigen::Vector3d> normalAt(int row, int col) const;
  /// Fraction of cells with a known height.
  double coverage() const;
  /// Throws Error(Input) if a layer's size differs from the geometry (names the layer).
  void validate() const;
};

}  // namespace footfall
