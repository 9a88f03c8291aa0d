#include "footfall/terrain/regions.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "footfall/core/angles.hpp"
#include "footfall/core/error.hpp"

namespace footfall::terrain {
namespace {

/// max over t in [lo, hi] of r cos(t + phase) - slope t, exactly (ends and stationary points).
double maxShiftedCosine(double r, double phase, double slope, double lo, double hi) {
  auto f = [&](double t) { return r * std::cos(t + phase) - slope * t; };
  double best = std::max(f(lo), f(hi));
  if (r <= 0.0 || std::abs(slope) > r) return best;  // monotone: the ends decide
  // f'(t) = -r sin(t + phase) - slope = 0  <=>  sin(t + phase) = -slope / r.
  const double s = std::asin(std::clamp(-slope / r, -1.0, 1.0));
  for (double base : {s, kPi - s}) {
    // all t = base - phase + 2 k pi inside [lo, hi]
    const double t0 = base - phase;
    const double k_min = std::ceil((lo - t0) / (2 * kPi));
    for (double k = k_min; t0 + 2 * kPi * k <= hi; k += 1.0) best = std::max(best, f(t0 + 2 * kPi * k));
  }
  return best;
}

struct Rect {
  int r0, r1, c0, c1;  // inclusive sub-cell ranges
};

/// Inclusive-exclusive 2D prefix sums of a 0/1 raster.
struct PrefixSum {
  int rows = 0, cols = 0;
  std::vector<int> s;
  template <class F>
  void build(int rows_, int cols_, F value) {
    rows = rows_;
    cols = cols_;
    s.assign(static_cast<std::size_t>(rows + 1) * (cols + 1), 0);
    // Running row sum plus the row above: one dependent addition per cell.
    for (int r = 0; r < rows; ++r) {
      const int* above = s.data() + idx(r, 1);
      int* row = s.data() + idx(r + 1, 1);
      int run = 0;
      for (int c = 0; c < cols; ++c) {
        run += value(r, c);
        row[c] = run + above[c];
      }
    }
  }
  std::size_t idx(int r, int c) const { return static_cast<std::size_t>(r) * (cols + 1) + c; }
  /// Sum over rows [r0, r1], cols [c0, c1] (inclusive; empty ranges give 0).
  int sum(int r0, int r1, int c0, int c1) const {
    r0 = std::max(r0, 0);
    c0 = std::max(c0, 0);
    r1 = std::min(r1, rows - 1);
    c1 = std::min(c1, cols - 1);
    if (r0 > r1 || c0 > c1) return 0;
    return s[idx(r1 + 1, c1 + 1)] - s[idx(r0, c1 + 1)] - s[idx(r1 + 1, c0)] + s[idx(r0, c0)];
  }
};

/// Closest point to the origin of the convex quadrilateral q (in order); nullopt if it contains the origin.
std::optional<Eigen::Vector2d> closestToOrigin(const std::array<Eigen::Vector2d, 4>& q) {
  bool inside = true;
  double sign = 0.0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d e = q[(i + 1) % 4] - q[i];
    const double cr = e.x() * (-q[i].y()) - e.y() * (-q[i].x());
    if (sign == 0.0) sign = cr;
    if (cr * sign < 0.0) inside = false;
  }
  if (inside) return std::nullopt;
  Eigen::Vector2d best = q[0];
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d a = q[i], e = q[(i + 1) % 4] - q[i];
    const double t = std::clamp(-a.dot(e) / std::max(e.squaredNorm(), 1e-300), 0.0, 1.0);
    const Eigen::Vector2d p = a + t * e;
    if (p.squaredNorm() < best.squaredNorm()) best = p;
  }
  return best;
}

struct Line {
  Eigen::Vector2d n;
  double b;  // n.x <= b
};

/// IRIS-style inflation of the rectangle `rect` (corners, centre, axes, half sizes) inside the
/// mask's cell union: one separating line per obstacle cell not yet excluded, nearest first in
/// the metric of the rectangle's inscribed ellipse; a line that would cut the rectangle is
/// replaced by the best separating axis between the rectangle and the cell.
ConvexPolygon2 inflate(const CellMask& mask, const std::vector<std::array<Eigen::Vector2d, 4>>& obstacles,
                       const std::array<Eigen::Vector2d, 4>& rect, const Eigen::Vector2d& e1, const Eigen::Vector2d& e2,
                       double half_u, double half_v) {
  const Eigen::Vector2d centre = 0.25 * (rect[0] + rect[1] + rect[2] + rect[3]);
  Eigen::Matrix2d E;
  E.col(0) = e1;
  E.col(1) = e2;
  const Eigen::Matrix2d D_inv = Eigen::Vector2d(1.0 / half_u, 1.0 / half_v).asDiagonal();
  const Eigen::Matrix2d M = D_inv * E.transpose();  // x -> ellipse coordinates u
  const double scale = mask.grid.resolution_m;
  const double eps = 1e-9 * scale;

  struct Candidate {
    double distance;
    std::size_t index;
    Eigen::Vector2d u_star;
  };
  std::vector<Candidate> order;
  order.reserve(obstacles.size());
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    std::array<Eigen::Vector2d, 4> u;
    for (int i = 0; i < 4; ++i) u[i] = M * (obstacles[k][i] - centre);
    const auto p = closestToOrigin(u);
    if (!p) return ConvexPolygon2::fromVertices({rect.begin(), rect.end()});  // centre in an obstacle: no inflation
    order.push_back({p->norm(), k, *p});
  }
  std::sort(order.begin(), order.end(), [](const Candidate& a, const Candidate& b) { return a.distance < b.distance; });

  auto rectMax = [&rect](const Eigen::Vector2d& n) {
    double m = -std::numeric_limits<double>::infinity();
    for (const auto& r : rect) m = std::max(m, n.dot(r));
    return m;
  };
  auto cellMin = [](const std::array<Eigen::Vector2d, 4>& q, const Eigen::Vector2d& n) {
    double m = std::numeric_limits<double>::infinity();
    for (const auto& p : q) m = std::min(m, n.dot(p));
    return m;
  };

  std::vector<Line> lines;
  for (const auto& cand : order) {
    const auto& q = obstacles[cand.index];
    bool excluded = false;
    for (const auto& l : lines)
      if (cellMin(q, l.n) >= l.b - eps) {
        excluded = true;
        break;
      }
    if (excluded) continue;
    Eigen::Vector2d n = (E * D_inv * cand.u_star).normalized();
    double b = cellMin(q, n);
    if (rectMax(n) > b + eps) {
      // The tangent line would cut the seed rectangle: use the separating axis (of the cell's
      // and the rectangle's edge normals) with the most room.
      double best_slack = -std::numeric_limits<double>::infinity();
      for (const Eigen::Vector2d& axis : {Eigen::Vector2d(1, 0), Eigen::Vector2d(0, 1), e1, e2}) {
        for (double sgn : {1.0, -1.0}) {
          const Eigen::Vector2d a = sgn * axis;
          const double ba = cellMin(q, a), slack = ba - rectMax(a);
          if (slack > best_slack) {
            best_slack = slack;
            n = a;
            b = ba;
          }
        }
      }
      if (best_slack < -eps) return ConvexPolygon2::fromVertices({rect.begin(), rect.end()});
    }
    lines.push_back({n, b});
  }
  // The mask window bounds everything (its border cells are outside the segment).
  const Eigen::Vector2d lo = mask.cellCorner(0, 0), hi = mask.cellCorner(mask.rows, mask.cols);
  Halfspaces2 h;
  h.A.resize(static_cast<Eigen::Index>(lines.size()) + 4, 2);
  h.b.resize(static_cast<Eigen::Index>(lines.size()) + 4);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    h.A.row(static_cast<Eigen::Index>(i)) = lines[i].n.transpose();
    h.b(static_cast<Eigen::Index>(i)) = lines[i].b;
  }
  const auto n0 = static_cast<Eigen::Index>(lines.size());
  h.A.row(n0) << 1, 0;
  h.b(n0) = hi.x();
  h.A.row(n0 + 1) << -1, 0;
  h.b(n0 + 1) = -lo.x();
  h.A.row(n0 + 2) << 0, 1;
  h.b(n0 + 2) = hi.y();
  h.A.row(n0 + 3) << 0, -1;
  h.b(n0 + 3) = -lo.y();
  ConvexPolygon2 poly = ConvexPolygon2::fromHalfspaces(h);
  const ConvexPolygon2 seed = ConvexPolygon2::fromVertices({rect.begin(), rect.end()});
  if (poly.empty() || poly.area() < seed.area() * (1.0 - 1e-9)) return seed;
  return poly;
}

}  // namespace

void forEachCellInside(const CellMask& mask, const ConvexPolygon2& poly, const std::function<void(int, int)>& f) {
  if (poly.empty()) return;
  const GridGeometry& geometry = mask.grid;
  const Halfspaces2 poly_h = poly.halfspaces();
  const std::vector<Eigen::Vector2d>& vs = poly.vertices();
  Eigen::Vector2d lo = vs.front(), hi = lo;
  for (const auto& v : vs) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double res = geometry.resolution_m;
  const Eigen::Vector2d corner = mask.cellCorner(0, 0);
  const int c0 = std::max(0, static_cast<int>(std::floor((lo.x() - corner.x()) / res)) - 1);
  const int c1 = std::min(mask.cols - 1, static_cast<int>(std::ceil((hi.x() - corner.x()) / res)) + 1);
  const int r0 = std::max(0, static_cast<int>(std::floor((lo.y() - corner.y()) / res)) - 1);
  const int r1 = std::min(mask.rows - 1, static_cast<int>(std::ceil((hi.y() - corner.y()) / res)) + 1);
  auto inside = [&](int r, int c) { return poly_h.contains(geometry.cellCenter(mask.row0 + r, mask.col0 + c), 1e-12); };
  auto visit = [&](int r, int a, int b) {
    for (int c = a; c <= b; ++c)
      if (mask.at(r, c)) f(mask.row0 + r, mask.col0 + c);
  };
  for (int r = r0; r <= r1; ++r) {
    // The chord of the row's centre line through the polygon, for a starting cell.
    const double y = geometry.cellCenter(mask.row0 + r, mask.col0).y();
    double xa = std::numeric_limits<double>::infinity(), xb = -xa;
    for (std::size_t i = 0; i < vs.size(); ++i) {
      const Eigen::Vector2d& p = vs[i];
      const Eigen::Vector2d& q = vs[(i + 1) % vs.size()];
      if ((p.y() - y) * (q.y() - y) > 0) continue;
      const double x = p.y() == q.y() ? p.x() : p.x() + (y - p.y()) / (q.y() - p.y()) * (q.x() - p.x());
      xa = std::min({xa, x, p.y() == q.y() ? q.x() : x});
      xb = std::max({xb, x, p.y() == q.y() ? q.x() : x});
    }
    int mid = -1;
    if (xa <= xb) mid = std::clamp(static_cast<int>(std::floor((0.5 * (xa + xb) - corner.x()) / res)), c0, c1);
    if (mid < 0 || !inside(r, mid)) {
      // No chord, or one too thin for its middle cell (a vertex grazing the row): test each cell.
      for (int c = c0; c <= c1; ++c)
        if (inside(r, c) && mask.at(r, c)) f(mask.row0 + r, mask.col0 + c);
      continue;
    }
    int a_lo = c0, a_hi = mid;  // first contained cell in (a_lo - 1, a_hi]
    if (inside(r, c0)) a_hi = c0;
    while (a_hi - a_lo > 1) {
      const int m = (a_lo + a_hi) / 2;
      (inside(r, m) ? a_hi : a_lo) = m;
    }
    int b_lo = mid, b_hi = c1;  // last contained cell in [b_lo, b_hi + 1)
    if (inside(r, c1)) b_lo = c1;
    while (b_hi - b_lo > 1) {
      const int m = (b_lo + b_hi) / 2;
      (inside(r, m) ? b_lo : b_hi) = m;
    }
    visit(r, a_hi, b_lo);
  }
}

CellMask CellMask::fromCells(const GridGeometry& grid, const std::vector<Eigen::Vector2i>& cells) {
  CellMask m;
  m.grid = grid;
  if (cells.empty()) return m;
  int rmin = cells.front().x(), rmax = rmin, cmin = cells.front().y(), cmax = cmin;
  for (const auto& c : cells) {
    rmin = std::min(rmin, c.x());
    rmax = std::max(rmax, c.x());
    cmin = std::min(cmin, c.y());
    cmax = std::max(cmax, c.y());
  }
  m.row0 = rmin - 1;
  m.col0 = cmin - 1;
  m.rows = rmax - rmin + 3;
  m.cols = cmax - cmin + 3;
  m.inside.assign(static_cast<std::size_t>(m.rows) * m.cols, 0);
  for (const auto& c : cells) m.inside[static_cast<std::size_t>(c.x() - m.row0) * m.cols + (c.y() - m.col0)] = 1;
  return m;
}

Eigen::Vector2d CellMask::cellCorner(int r, int c) const {
  return grid.origin + grid.resolution_m * Eigen::Vector2d(col0 + c, row0 + r);
}

int CellMask::count() const {
  return static_cast<int>(std::count(inside.begin(), inside.end(), static_cast<unsigned char>(1)));
}

std::vector<Eigen::Vector2d> CellMask::cornerPoints() const {
  // The hull of a union of cells is the hull of the outer corners of each row's first and
  // last inside cell (every other cell of the row lies between them).
  std::vector<Eigen::Vector2d> pts;
  for (int r = 0; r < rows; ++r) {
    const unsigned char* row = inside.data() + static_cast<std::size_t>(r) * cols;
    int first = -1, last = -1;
    for (int c = 0; c < cols; ++c)
      if (row[c]) {
        if (first < 0) first = c;
        last = c;
      }
    if (first < 0) continue;
    pts.push_back(cellCorner(r, first));
    pts.push_back(cellCorner(r + 1, first));
    pts.push_back(cellCorner(r, last + 1));
    pts.push_back(cellCorner(r + 1, last + 1));
  }
  return pts;
}

namespace {

/// One separable pass of a (2 k + 1)-cell window along every row (horizontal) or every column
/// (vertical) of a rows x cols 0/1 raster, cells outside counting as 0: erosion keeps a cell
/// whose whole window is inside, dilation one whose window holds any inside cell. The vertical
/// pass runs row by row over per-column window counts, so both passes read memory in order.
std::vector<unsigned char> windowPass(const std::vector<unsigned char>& in, int rows, int cols, int k, bool horizontal, bool erode) {
  std::vector<unsigned char> out(in.size(), 0);
  const int full = 2 * k + 1;
  if (horizontal) {
    for (int r = 0; r < rows; ++r) {
      const unsigned char* row = in.data() + static_cast<std::size_t>(r) * cols;
      unsigned char* dst = out.data() + static_cast<std::size_t>(r) * cols;
      int count = 0;
      for (int j = 0; j < std::min(k, cols); ++j) count += row[j];
      for (int c = 0; c < cols; ++c) {
        if (c + k < cols) count += row[c + k];
        dst[c] = (erode ? count == full : count > 0) ? 1 : 0;
        if (c - k >= 0) count -= row[c - k];
      }
    }
    return out;
  }
  std::vector<int> count(static_cast<std::size_t>(cols), 0);
  auto addRow = [&](int r, int sign) {
    const unsigned char* row = in.data() + static_cast<std::size_t>(r) * cols;
    for (int c = 0; c < cols; ++c) count[static_cast<std::size_t>(c)] += sign * row[c];
  };
  for (int r = 0; r < std::min(k, rows); ++r) addRow(r, 1);
  for (int r = 0; r < rows; ++r) {
    if (r + k < rows) addRow(r + k, 1);
    unsigned char* dst = out.data() + static_cast<std::size_t>(r) * cols;
    for (int c = 0; c < cols; ++c) dst[c] = (erode ? count[static_cast<std::size_t>(c)] == full : count[static_cast<std::size_t>(c)] > 0) ? 1 : 0;
    if (r - k >= 0) addRow(r - k, -1);
  }
  return out;
}

}  // namespace

CellMask opened(const CellMask& mask, int k) {
  // Erosion then dilation, each as a row pass and a column pass.
  CellMask out = mask;
  const int R = mask.rows, C = mask.cols;
  out.inside = windowPass(windowPass(windowPass(windowPass(mask.inside, R, C, k, true, true), R, C, k, false, true), R, C, k, true, false), R, C, k, false, false);
  return out;
}

double dominantDirection(const CellMask& mask, double heading_rad) {
  // The rectangle around the segment's bulk: a fringe of edge cells along a neighbour's
  // boundary (a tongue two cells wide down the side of a tilted block) would turn it.
  const CellMask bulk = opened(mask, 2);
  const ConvexPolygon2 hull = convexHullRegion(bulk.count() > 0 ? bulk : mask);
  if (hull.empty()) return heading_rad;
  const auto& v = hull.vertices();
  double best_area = std::numeric_limits<double>::infinity(), best_angle = heading_rad;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Eigen::Vector2d e = v[(i + 1) % v.size()] - v[i];
    if (e.norm() < 1e-12) continue;
    const Eigen::Vector2d u = e.normalized(), w(-u.y(), u.x());
    double umin = 1e300, umax = -1e300, wmin = 1e300, wmax = -1e300;
    for (const auto& p : v) {
      umin = std::min(umin, u.dot(p));
      umax = std::max(umax, u.dot(p));
      wmin = std::min(wmin, w.dot(p));
      wmax = std::max(wmax, w.dot(p));
    }
    const double area = (umax - umin) * (wmax - wmin);
    if (area < best_area * (1.0 - 1e-9)) {
      best_area = area;
      best_angle = std::atan2(u.y(), u.x());
    }
  }
  return heading_rad + std::remainder(best_angle - heading_rad, kPi / 2);
}

Eigen::Vector2d sweptFootExtents(const ConvexPolygon2& foot, double axis_yaw_rad, double yaw_min_rad, double yaw_max_rad) {
  Eigen::Vector2d ext = Eigen::Vector2d::Zero();
  for (int axis = 0; axis < 2; ++axis) {
    const double alpha = axis_yaw_rad + axis * kPi / 2;
    for (double sgn : {0.0, kPi}) {
      for (const auto& v : foot.vertices()) {
        const double r = v.norm(), psi = std::atan2(v.y(), v.x());
        ext(axis) = std::max(ext(axis), maxShiftedCosine(r, psi - alpha - sgn, 0.0, yaw_min_rad, yaw_max_rad));
      }
    }
  }
  return ext;
}

ConvexPolygon2 convexHullRegion(const CellMask& mask) { return ConvexPolygon2::fromVertices(mask.cornerPoints()); }

std::vector<ConvexPolygon2> innerConvexRegions(const CellMask& mask, const InnerRegionOptions& opt) {
  std::vector<ConvexPolygon2> out;
  if (mask.count() == 0) return out;
  const double res = mask.grid.resolution_m;
  const bool aligned = std::abs(opt.direction_rad) < 1e-9;
  const Eigen::Vector2d e1 = aligned ? Eigen::Vector2d(1, 0) : Eigen::Vector2d(std::cos(opt.direction_rad), std::sin(opt.direction_rad));
  const Eigen::Vector2d e2(-e1.y(), e1.x());
  const Eigen::Vector2d X0 = mask.cellCorner(0, 0);

  // Raster of sub-cells in the rectangle frame: free when every heightmap cell its xy bounding
  // box touches is inside the segment (exactly the mask when aligned; conservative otherwise).
  PrefixSum mask_sum;
  mask_sum.build(mask.rows, mask.cols, [&](int r, int c) { return mask.at(r, c) ? 1 : 0; });
  double umin = 0, vmin = 0;
  int nu = mask.cols, nv = mask.rows;
  if (!aligned) {
    umin = vmin = std::numeric_limits<double>::infinity();
    double umax = -umin, vmax = -umin;
    for (const auto& p : mask.cornerPoints()) {
      umin = std::min(umin, e1.dot(p));
      umax = std::max(umax, e1.dot(p));
      vmin = std::min(vmin, e2.dot(p));
      vmax = std::max(vmax, e2.dot(p));
    }
    nu = static_cast<int>(std::ceil((umax - umin) / res));
    nv = static_cast<int>(std::ceil((vmax - vmin) / res));
  }
  auto subCorner = [&](double i, double j) -> Eigen::Vector2d {
    if (aligned) return X0 + res * Eigen::Vector2d(i, j);
    return (umin + i * res) * e1 + (vmin + j * res) * e2;
  };
  std::vector<unsigned char> freeCell(static_cast<std::size_t>(nu) * nv, 0);
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      bool f;
      if (aligned) {
        f = mask.at(j, i);
      } else {
        Eigen::Vector2d lo = subCorner(i, j), hi = lo;
        for (const auto& p : {subCorner(i + 1, j), subCorner(i, j + 1), subCorner(i + 1, j + 1)}) {
          lo = lo.cwiseMin(p);
          hi = hi.cwiseMax(p);
        }
        const int c0 = static_cast<int>(std::floor((lo.x() - X0.x()) / res + 1e-9));
        const int c1 = static_cast<int>(std::ceil((hi.x() - X0.x()) / res - 1e-9)) - 1;
        const int r0 = static_cast<int>(std::floor((lo.y() - X0.y()) / res + 1e-9));
        const int r1 = static_cast<int>(std::ceil((hi.y() - X0.y()) / res - 1e-9)) - 1;
        f = r0 >= 0 && c0 >= 0 && r1 < mask.rows && c1 < mask.cols &&
            mask_sum.sum(r0, r1, c0, c1) == (r1 - r0 + 1) * (c1 - c0 + 1);
      }
      freeCell[static_cast<std::size_t>(j) * nu + i] = f ? 1 : 0;
    }

  // Maximal free rectangles (histogram method: for each row and column, the widest rectangle of
  // the column's free height ending at that row).
  std::vector<Rect> candidates;
  std::vector<int> height(static_cast<std::size_t>(nu), 0), left(static_cast<std::size_t>(nu)), right(static_cast<std::size_t>(nu));
  std::vector<int> stack;
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) height[i] = freeCell[static_cast<std::size_t>(j) * nu + i] ? height[i] + 1 : 0;
    stack.clear();
    for (int i = 0; i < nu; ++i) {
      while (!stack.empty() && height[stack.back()] >= height[i]) stack.pop_back();
      left[i] = stack.empty() ? 0 : stack.back() + 1;
      stack.push_back(i);
    }
    stack.clear();
    for (int i = nu - 1; i >= 0; --i) {
      while (!stack.empty() && height[stack.back()] >= height[i]) stack.pop_back();
      right[i] = stack.empty() ? nu - 1 : stack.back() - 1;
      stack.push_back(i);
    }
    for (int i = 0; i < nu; ++i) {
      if (height[i] == 0) continue;
      if (i > 0 && height[i - 1] == height[i]) continue;  // same rectangle as its left neighbour
      // only rectangles that cannot grow downward either (maximal in all directions)
      if (j + 1 < nv) {
        bool grows = true;
        for (int k = left[i]; k <= right[i] && grows; ++k) grows = freeCell[static_cast<std::size_t>(j + 1) * nu + k] != 0;
        if (grows) continue;
      }
      candidates.push_back({j - height[i] + 1, j, left[i], right[i]});
    }
  }

  // Greedy cover of the foot-centre points (sub-cell centres) by shrunk rectangles.
  const double ex = opt.foot_half_extents.x() / res, ey = opt.foot_half_extents.y() / res;
  auto shrunk = [&](const Rect& r) {
    return Rect{static_cast<int>(std::ceil(r.r0 + ey - 0.5 - 1e-9)), static_cast<int>(std::floor(r.r1 + 1 - ey - 0.5 + 1e-9)),
                static_cast<int>(std::ceil(r.c0 + ex - 0.5 - 1e-9)), static_cast<int>(std::floor(r.c1 + 1 - ex - 0.5 + 1e-9))};
  };
  std::vector<unsigned char> uncovered = freeCell;
  // Obstacles: the cells outside the mask that touch it (8-neighbours), in row-major order.
  std::vector<std::array<Eigen::Vector2d, 4>> obstacles;
  {
    const std::vector<unsigned char> near =
        windowPass(windowPass(mask.inside, mask.rows, mask.cols, 1, true, false), mask.rows, mask.cols, 1, false, false);
    for (int r = 0; r < mask.rows; ++r)
      for (int c = 0; c < mask.cols; ++c) {
        const std::size_t i = static_cast<std::size_t>(r) * mask.cols + c;
        if (mask.inside[i] || !near[i]) continue;
        obstacles.push_back({mask.cellCorner(r, c), mask.cellCorner(r, c + 1), mask.cellCorner(r + 1, c + 1), mask.cellCorner(r + 1, c)});
      }
  }
  PrefixSum cover;
  for (int k = 0; k < opt.max_regions; ++k) {
    cover.build(nv, nu, [&](int r, int c) { return static_cast<int>(uncovered[static_cast<std::size_t>(r) * nu + c]); });
    int best = -1, best_new = 0, best_total = 0;
    for (std::size_t n = 0; n < candidates.size(); ++n) {
      const Rect s = shrunk(candidates[n]);
      if (s.r0 > s.r1 || s.c0 > s.c1) continue;
      const int fresh = cover.sum(s.r0, s.r1, s.c0, s.c1);
      if (fresh > best_new) {
        best_new = fresh;
        best = static_cast<int>(n);
        best_total = (s.r1 - s.r0 + 1) * (s.c1 - s.c0 + 1);
      }
    }
    // A further region must add a good part of its own area, or a useful patch on its own: on a
    // large floor the maximal rectangle that reaches a strip the first one left out (along a
    // block's foot, say) is mostly overlap, yet that strip is where the next step lands.
    const double fresh_m2 = best_new * res * res;
    const bool useful_patch = opt.min_new_area_m2 > 0 && fresh_m2 >= opt.min_new_area_m2;
    if (best < 0 || (best_new < opt.min_new_coverage * best_total && !useful_patch)) break;
    const Rect& rc = candidates[static_cast<std::size_t>(best)];
    const Rect s = shrunk(rc);
    for (int r = s.r0; r <= s.r1; ++r)
      for (int c = s.c0; c <= s.c1; ++c) uncovered[static_cast<std::size_t>(r) * nu + c] = 0;
    const std::array<Eigen::Vector2d, 4> corners = {subCorner(rc.c0, rc.r0), subCorner(rc.c1 + 1, rc.r0),
                                                    subCorner(rc.c1 + 1, rc.r1 + 1), subCorner(rc.c0, rc.r1 + 1)};
    out.push_back(inflate(mask, obstacles, corners, e1, e2, 0.5 * (rc.c1 - rc.c0 + 1) * res, 0.5 * (rc.r1 - rc.r0 + 1) * res));
  }
  return out;
}

FootHalfspaces shrinkForFoot(const ConvexPolygon2& region, const ConvexPolygon2& foot, double yaw_min_rad, double yaw_max_rad) {
  if (region.empty() || foot.empty()) fail(ErrorCategory::Input, "foot shrinkage of an empty polygon");
  if (!(yaw_min_rad <= yaw_max_rad)) fail(ErrorCategory::Input, "yaw interval [{}, {}] is empty", yaw_min_rad, yaw_max_rad);
  const Halfspaces2 h = region.halfspaces();
  const int n = h.size();
  FootHalfspaces out;
  out.A.resize(n + 2, 3);
  out.b.resize(n + 2);
  constexpr int kSamples = 33;
  const double width = yaw_max_rad - yaw_min_rad;
  // Polar form of the foot's vertices and the sampled yaws, once (trigonometry dominated here).
  const std::size_t nv = foot.vertices().size();
  std::vector<double> radius(nv), angle(nv);
  for (std::size_t j = 0; j < nv; ++j) {
    radius[j] = foot.vertices()[j].norm();
    angle[j] = std::atan2(foot.vertices()[j].y(), foot.vertices()[j].x());
  }
  std::array<double, kSamples> t{}, cos_t{}, sin_t{};
  for (int k = 0; k < kSamples; ++k) {
    t[k] = yaw_min_rad + width * k / (kSamples - 1);
    cos_t[k] = std::cos(t[k]);
    sin_t[k] = std::sin(t[k]);
  }
  std::vector<double> cos_phi(nv), sin_phi(nv);
  for (int i = 0; i < n; ++i) {
    const double alpha = std::atan2(h.A(i, 1), h.A(i, 0));
    for (std::size_t j = 0; j < nv; ++j) {
      cos_phi[j] = radius[j] * std::cos(angle[j] - alpha);
      sin_phi[j] = radius[j] * std::sin(angle[j] - alpha);
    }
    // support(t_k) = max over foot vertices of a_i . R(t_k) v = r_v cos(t_k + psi_v - alpha)
    auto support = [&](int k) {
      double m = -std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < nv; ++j) m = std::max(m, cos_t[k] * cos_phi[j] - sin_t[k] * sin_phi[j]);
      return m;
    };
    // Yaw slope d: keep the line through the support's maximum at an end of the interval as
    // steep as it can be while staying above the support (more room at the other yaws); the
    // offset c is then the exact max of support(t) - d t, so the row is conservative.
    double d = 0.0;
    if (width > 1e-12) {
      std::array<double, kSamples> sup{};
      int kmax = 0;
      for (int k = 0; k < kSamples; ++k) {
        sup[k] = support(k);
        if (sup[k] > sup[kmax]) kmax = k;
      }
      if (kmax == 0) {
        d = -std::numeric_limits<double>::infinity();
        for (int k = 1; k < kSamples; ++k) d = std::max(d, (sup[k] - sup[0]) / (t[k] - t[0]));
      } else if (kmax == kSamples - 1) {
        d = std::numeric_limits<double>::infinity();
        for (int k = 0; k < kSamples - 1; ++k) d = std::min(d, (sup[kmax] - sup[k]) / (t[kmax] - t[k]));
      }
    }
    double c = -std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < nv; ++j) c = std::max(c, maxShiftedCosine(radius[j], angle[j] - alpha, d, yaw_min_rad, yaw_max_rad));
    out.A.row(i) << h.A(i, 0), h.A(i, 1), d;
    out.b(i) = h.b(i) - c;
  }
  out.A.row(n) << 0, 0, 1;
  out.b(n) = yaw_max_rad;
  out.A.row(n + 1) << 0, 0, -1;
  out.b(n + 1) = -yaw_min_rad;
  return out;
}

ConvexPolygon2 footCentreSet(const FootHalfspaces& f, double yaw_rad) {
  Halfspaces2 h;
  std::vector<int> rows;
  for (int i = 0; i < f.b.size(); ++i) {
    if (f.A.row(i).head<2>().norm() < 1e-12) {
      if (f.A(i, 2) * yaw_rad > f.b(i) + 1e-12) return {};
      continue;
    }
    rows.push_back(i);
  }
  h.A.resize(static_cast<Eigen::Index>(rows.size()), 2);
  h.b.resize(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t k = 0; k < rows.size(); ++k) {
    h.A.row(static_cast<Eigen::Index>(k)) = f.A.row(rows[k]).head<2>();
    h.b(static_cast<Eigen::Index>(k)) = f.b(rows[k]) - f.A(rows[k], 2) * yaw_rad;
  }
  if (rows.size() < 3) return {};
  return ConvexPolygon2::fromHalfspaces(h);
}

}  // namespace footfall::terrain
