#include "footfall/core/polygon.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "footfall/core/error.hpp"

namespace footfall {
namespace {

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Sutherland-Hodgman clip of a convex polygon by a.p <= b.
std::vector<Eigen::Vector2d> clip(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& a, double b) {
  std::vector<Eigen::Vector2d> out;
  const std::size_t n = poly.size();
  out.reserve(n + 1);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = poly[i];
    const Eigen::Vector2d& q = poly[(i + 1) % n];
    const double dp = a.dot(p) - b, dq = a.dot(q) - b;
    if (dp <= 0) out.push_back(p);
    if ((dp < 0 && dq > 0) || (dp > 0 && dq < 0)) {
      const double t = dp / (dp - dq);
      out.push_back(p + t * (q - p));
    }
  }
  return out;
}

}  // namespace

bool Halfspaces2::contains(const Eigen::Vector2d& p, double tolerance) const {
  return maxViolation(p) <= tolerance;
}

double Halfspaces2::maxViolation(const Eigen::Vector2d& p) const {
  // Row by row: `(A * p - b).maxCoeff()` evaluates the product into a heap temporary, and
  // containment tests run per cell and per sample.
  double worst = -std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < b.size(); ++i) {
    const double v = A(i, 0) * p.x() + A(i, 1) * p.y() - b(i);
    if (std::isnan(v)) return v;  // a NaN point is in no polygon
    worst = std::max(worst, v);
  }
  return worst;
}

ConvexPolygon2 ConvexPolygon2::fromVertices(const std::vector<Eigen::Vector2d>& points) {
  std::vector<Eigen::Vector2d> pts;
  pts.reserve(points.size());
  for (const auto& p : points) {
    if (!p.allFinite()) fail(ErrorCategory::Input, "polygon vertex is not finite");
    pts.push_back(p);
  }
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return {};
  // Andrew's monotone chain; "<= eps" drops collinear points.
  double scale = 0.0;
  for (const auto& p : pts) scale = std::max(scale, p.cwiseAbs().maxCoeff());
  const double eps = 1e-12 * std::max(1.0, scale * scale);
  std::vector<Eigen::Vector2d> hull(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= eps) --k;
    hull[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i]) <= eps) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  if (hull.size() < 3) return {};
  return ConvexPolygon2(std::move(hull));
}

ConvexPolygon2 ConvexPolygon2::fromHalfspaces(const Halfspaces2& h) {
  if (h.A.rows() != h.b.size()) fail(ErrorCategory::Input, "half-spaces: A has {} rows but b has {}", h.A.rows(), h.b.size());
  if (!h.A.allFinite() || !h.b.allFinite()) fail(ErrorCategory::Input, "half-spaces contain non-finite values");
  double scale = 1.0;
  for (int i = 0; i < h.size(); ++i)
    if (h.A.row(i).norm() > 1e-12) scale = std::max(scale, std::abs(h.b(i)) / h.A.row(i).norm());
  auto clipAll = [&h](std::vector<Eigen::Vector2d> poly) {
    for (int i = 0; i < h.size() && !poly.empty(); ++i) {
      const Eigen::Vector2d a = h.A.row(i).transpose();
      const double n = a.norm();
      if (n <= 1e-12) {
        if (h.b(i) < 0) return std::vector<Eigen::Vector2d>{};  // 0 <= negative: infeasible
        continue;
      }
      poly = clip(poly, a / n, h.b(i) / n);
    }
    return poly;
  };
  auto box = [](const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
    return std::vector<Eigen::Vector2d>{{lo.x(), lo.y()}, {hi.x(), lo.y()}, {hi.x(), hi.y()}, {lo.x(), hi.y()}};
  };
  // Pass 1 clips a box far larger than any terrain: touching it means the set is unbounded.
  const double big = 1e6 * scale;
  std::vector<Eigen::Vector2d> poly = clipAll(box(Eigen::Vector2d(-big, -big), Eigen::Vector2d(big, big)));
  if (poly.empty()) return {};
  Eigen::Vector2d lo = poly.front(), hi = poly.front();
  for (const auto& p : poly) {
    if (p.cwiseAbs().maxCoeff() >= 0.5 * big) fail(ErrorCategory::Numeric, "half-space intersection is unbounded");
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // Pass 2 starts again from a box just around the result, so vertices are not computed
  // from edges a million times longer than the polygon (which costs ~6 digits).
  const Eigen::Vector2d margin = Eigen::Vector2d::Constant(0.1 * (hi - lo).maxCoeff() + 1e-9 * scale);
  poly = clipAll(box(lo - margin, hi + margin));
  ConvexPolygon2 result = fromVertices(poly);
  if (result.area() <= 1e-14 * scale * scale) return {};
  return result;
}

ConvexPolygon2 ConvexPolygon2::rectangle(double size_x, double size_y, const Eigen::Vector2d& center, double yaw_rad) {
  if (!(size_x > 0) || !(size_y > 0)) fail(ErrorCategory::Input, "rectangle size must be positive, got {} x {}", size_x, size_y);
  const double hx = size_x / 2, hy = size_y / 2;
  ConvexPolygon2 r({{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}});
  return r.transformed(yaw_rad, center);
}

Halfspaces2 ConvexPolygon2::halfspaces() const {
  Halfspaces2 h;
  const int n = static_cast<int>(vertices_.size());
  if (empty()) {
    // An infeasible pair of constraints, so "contains" is false everywhere.
    h.A.resize(2, 2);
    h.A << 1, 0, -1, 0;
    h.b = Eigen::Vector2d(-1, -1);
    return h;
  }
  h.A.resize(n, 2);
  h.b.resize(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d& p = vertices_[i];
    const Eigen::Vector2d& q = vertices_[(i + 1) % n];
    const Eigen::Vector2d e = q - p;
    const Eigen::Vector2d outward = Eigen::Vector2d(e.y(), -e.x()).normalized();  // CCW: right of edge
    h.A.row(i) = outward.transpose();
    h.b(i) = outward.dot(p);
  }
  return h;
}

bool ConvexPolygon2::contains(const Eigen::Vector2d& p, double tolerance) const {
  if (empty()) return false;
  return halfspaces().contains(p, tolerance);
}

double ConvexPolygon2::area() const {
  if (empty()) return 0.0;
  double twice = 0.0;
  for (std::size_t i = 0; i < vertices_.size(); ++i) {
    const auto& p = vertices_[i];
    const auto& q = vertices_[(i + 1) % vertices_.size()];
    twice += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * twice;
}

Eigen::Vector2d ConvexPolygon2::centroid() const {
  if (empty()) fail(ErrorCategory::Numeric, "centroid of an empty polygon");
  double twice_area = 0.0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  const Eigen::Vector2d o = vertices_.front();  // shift for numerical stability
  for (std::size_t i = 0; i < vertices_.size(); ++i) {
    const Eigen::Vector2d p = vertices_[i] - o;
    const Eigen::Vector2d q = vertices_[(i + 1) % vertices_.size()] - o;
    const double w = p.x() * q.y() - q.x() * p.y();
    twice_area += w;
    c += w * (p + q);
  }
  return o + c / (3.0 * twice_area);
}

ConvexPolygon2 ConvexPolygon2::transformed(double yaw_rad, const Eigen::Vector2d& translation) const {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  std::vector<Eigen::Vector2d> out;
  out.reserve(vertices_.size());
  for (const auto& v : vertices_) out.emplace_back(c * v.x() - s * v.y() + translation.x(), s * v.x() + c * v.y() + translation.y());
  return ConvexPolygon2(std::move(out));  // rotation keeps the order counter-clockwise
}

ConvexPolygon2 ConvexPolygon2::intersection(const ConvexPolygon2& other) const {
  if (empty() || other.empty()) return {};
  std::vector<Eigen::Vector2d> poly = vertices_;
  const Halfspaces2 h = other.halfspaces();
  for (int i = 0; i < h.size() && !poly.empty(); ++i) poly = clip(poly, h.A.row(i).transpose(), h.b(i));
  return fromVertices(poly);
}

ConvexPolygon2 ConvexPolygon2::minkowskiShrink(const ConvexPolygon2& shape) const {
  if (empty() || shape.empty()) return {};
  // x + S ⊂ P  <=>  for every edge (a, b) of P:  a.x <= b - max_{s in S} a.s  (the support function).
  Halfspaces2 h = halfspaces();
  for (int i = 0; i < h.size(); ++i) {
    double support = -std::numeric_limits<double>::infinity();
    for (const auto& s : shape.vertices()) support = std::max(support, h.A.row(i).dot(s));
    h.b(i) -= support;
  }
  return fromHalfspaces(h);
}

}  // namespace footfall
