#pragma once
// Convex polygons in the plane, in both vertex form (counter-clockwise) and half-space form
// A p <= b (DESIGN.md §3: safe regions are given as half-spaces).

#include <vector>

#include <Eigen/Core>

namespace footfall {

/// Half-space form {p : A p <= b}. Rows of A are outward normals (unit length when produced
/// by ConvexPolygon2).
struct Halfspaces2 {
  Eigen::Matrix<double, Eigen::Dynamic, 2> A;
  Eigen::VectorXd b;

  int size() const { return static_cast<int>(b.size()); }
  bool contains(const Eigen::Vector2d& p, double tolerance = 1e-9) const;
  /// max_i (A_i p - b_i): negative strictly inside, zero on the boundary.
  double maxViolation(const Eigen::Vector2d& p) const;
};

class ConvexPolygon2 {
 public:
  /// The empty polygon.
  ConvexPolygon2() = default;

  /// Convex hull of the points (any order; duplicates and collinear points are dropped).
  static ConvexPolygon2 fromVertices(const std::vector<Eigen::Vector2d>& points);
  /// Intersection of the half-spaces A p <= b. Throws Error(Numeric) when the intersection is
  /// unbounded; returns the empty polygon when it is empty or degenerate (zero area).
  static ConvexPolygon2 fromHalfspaces(const Halfspaces2& halfspaces);
  /// Axis-aligned rectangle of the given size centred at `center`, rotated by `yaw_rad`.
  static ConvexPolygon2 rectangle(double size_x, double size_y,
                                  const Eigen::Vector2d& center = Eigen::Vector2d::Zero(),
                                  double yaw_rad = 0.0);

  /// Counter-clockwise vertices without repetition. On a temporary polygon the vertices are
  /// returned by value, so `for (auto& v : a.intersection(b).vertices())` is safe.
  const std::vector<Eigen::Vector2d>& vertices() const& { return vertices_; }
  std::vector<Eigen::Vector2d> vertices() && { return std::move(vertices_); }
  bool empty() const { return vertices_.size() < 3; }
  /// One half-space per edge, unit outward normals, in edge order.
  Halfspaces2 halfspaces() const;

  bool contains(const Eigen::Vector2d& p, double tolerance = 1e-9) const;
  double area() const;
  Eigen::Vector2d centroid() const;

  /// Rotate by yaw about the origin, then translate.
  ConvexPolygon2 transformed(double yaw_rad, const Eigen::Vector2d& translation) const;
  ConvexPolygon2 intersection(const ConvexPolygon2& other) const;

  /// Minkowski difference: the set of reference points x such that `shape` translated by x
  /// lies entirely inside this polygon. `shape` is given relative to its reference point
  /// (e.g. a foot rectangle centred at the origin). Exact for convex polygons.
  ConvexPolygon2 minkowskiShrink(const ConvexPolygon2& shape) const;

 private:
  explicit ConvexPolygon2(std::vector<Eigen::Vector2d> ccw_vertices) : vertices_(std::move(ccw_vertices)) {}
  std::vector<Eigen::Vector2d> vertices_;
};

}  // namespace footfall
