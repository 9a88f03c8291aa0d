#include "formulation.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <tuple>

#include <Eigen/LU>
#include <fmt/format.h>

#include "footfall/core/angles.hpp"
#include "footfall/core/error.hpp"

namespace footfall::planning::detail {

namespace {

// Vertices of {p in R^3 : A p <= b} by enumerating triples of rows (regions have few rows).
std::vector<Eigen::Vector3d> polytopeVertices(const Eigen::Matrix<double, Eigen::Dynamic, 3>& A, const Eigen::VectorXd& b) {
  std::vector<Eigen::Vector3d> out;
  const int m = static_cast<int>(A.rows());
  for (int i = 0; i < m; ++i)
    for (int j = i + 1; j < m; ++j)
      for (int k = j + 1; k < m; ++k) {
        Eigen::Matrix3d M;
        M.row(0) = A.row(i);
        M.row(1) = A.row(j);
        M.row(2) = A.row(k);
        const double det = M.determinant();
        if (std::abs(det) < 1e-12) continue;
        const Eigen::Vector3d p = M.inverse() * Eigen::Vector3d(b(i), b(j), b(k));
        if (((A * p - b).array() <= 1e-9 * (1.0 + b.array().abs())).all()) out.push_back(p);
      }
  return out;
}

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

}  // namespace

std::vector<Eigen::Vector2d> convexHull(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  pts.erase(std::unique(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return (a - b).norm() < 1e-12; }), pts.end());
  if (pts.size() < 3) return pts;
  std::vector<Eigen::Vector2d> h(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p) <= 1e-14) --k;
    h[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i]) <= 1e-14) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
  return h;
}

namespace {
double pointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double L2 = ab.squaredNorm();
  const double t = L2 > 0 ? std::clamp((p - a).dot(ab) / L2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}
// True if some edge normal of P separates P from Q.
bool separatedBy(const std::vector<Eigen::Vector2d>& P, const std::vector<Eigen::Vector2d>& Q) {
  for (std::size_t i = 0; i < P.size(); ++i) {
    const Eigen::Vector2d e = P[(i + 1) % P.size()] - P[i];
    const Eigen::Vector2d nrm(e.y(), -e.x());
    double pmax = -kInf, qmin = kInf;
    for (const auto& p : P) pmax = std::max(pmax, nrm.dot(p));
    for (const auto& q : Q) qmin = std::min(qmin, nrm.dot(q));
    if (qmin > pmax) return true;
  }
  return false;
}
}  // namespace

double polygonDistance(const std::vector<Eigen::Vector2d>& P, const std::vector<Eigen::Vector2d>& Q) {
  if (P.empty() || Q.empty()) return kInf;
  if (P.size() >= 3 && Q.size() >= 3 && !separatedBy(P, Q) && !separatedBy(Q, P)) return 0.0;
  // A single point inside a convex polygon is at distance 0, not at the distance to its edges
  // (a stance foot in the middle of a large floor region is within reach of it).
  if (P.size() == 1 && Q.size() >= 3 && !separatedBy(Q, P)) return 0.0;
  if (Q.size() == 1 && P.size() >= 3 && !separatedBy(P, Q)) return 0.0;
  double d = kInf;
  for (std::size_t i = 0; i < Q.size(); ++i)
    for (const auto& p : P) d = std::min(d, pointSegmentDistance(p, Q[i], Q[(i + 1) % Q.size()]));
  for (std::size_t i = 0; i < P.size(); ++i)
    for (const auto& q : Q) d = std::min(d, pointSegmentDistance(q, P[i], P[(i + 1) % P.size()]));
  return d;
}

Halfplanes hullRows(std::vector<Eigen::Vector2d> pts) {
  Halfplanes hp;
  const std::vector<Eigen::Vector2d> hull = convexHull(pts);
  if (hull.size() >= 3) {
    const int m = static_cast<int>(hull.size());
    hp.N.resize(m, 2);
    hp.h.resize(m);
    for (int i = 0; i < m; ++i) {
      const Eigen::Vector2d& a = hull[static_cast<std::size_t>(i)];
      const Eigen::Vector2d& b = hull[static_cast<std::size_t>((i + 1) % m)];
      Eigen::Vector2d nrm(b.y() - a.y(), a.x() - b.x());  // outward for a counter-clockwise hull
      nrm.normalize();
      hp.N.row(i) = nrm.transpose();
      hp.h(i) = nrm.dot(a) + 1e-12;
    }
    return hp;
  }
  // Degenerate (a point or a segment): its bounding box, a valid if looser relaxation.
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(kInf), hi = Eigen::Vector2d::Constant(-kInf);
  for (const auto& p : pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  hp.N.resize(4, 2);
  hp.h.resize(4);
  hp.N << 1, 0, -1, 0, 0, 1, 0, -1;
  hp.h << hi.x(), -lo.x(), hi.y(), -lo.y();
  return hp;
}

int Formulation::segmentOf(double yaw) const {
  const int K = segments();
  for (int q = 0; q < K - 1; ++q)
    if (yaw <= breaks[static_cast<std::size_t>(q + 1)]) return q;
  return K - 1;
}

Eigen::Vector2d Formulation::chordCosSin(double yaw) const {
  const int q = segmentOf(yaw);
  const auto& cl = cos_line[static_cast<std::size_t>(q)];
  const auto& sl = sin_line[static_cast<std::size_t>(q)];
  return {cl.x() * yaw + cl.y(), sl.x() * yaw + sl.y()};
}

Eigen::Vector2d Formulation::goalTarget(Side side) const {
  const double sgn = side == Side::Left ? 1.0 : -1.0;
  const double h = 0.5 * width_nominal * sgn;
  return {goal.x() - std::sin(goal.z()) * h, goal.y() + std::cos(goal.z()) * h};
}

namespace {
std::vector<int> unionOf(const std::vector<RegionInfo>& regions, const std::vector<int>& from,
                         const std::array<std::vector<int>, 2> RegionInfo::*rel, int side) {
  std::vector<char> mark(regions.size(), 0);
  for (int r : from)
    for (int t : (regions[static_cast<std::size_t>(r)].*rel)[static_cast<std::size_t>(side)]) mark[static_cast<std::size_t>(t)] = 1;
  std::vector<int> out;
  for (std::size_t i = 0; i < mark.size(); ++i)
    if (mark[i]) out.push_back(static_cast<int>(i));
  return out;
}
int sideIndex(Side s) { return s == Side::Left ? 0 : 1; }
}  // namespace

std::vector<int> Formulation::successorsOf(const std::vector<int>& from, int k) const {
  return unionOf(regions, from, &RegionInfo::successors, sideIndex(sideOf(k)));
}

std::vector<int> Formulation::predecessorsOf(const std::vector<int>& to, int k) const {
  return unionOf(regions, to, &RegionInfo::predecessors, sideIndex(sideOf(k)));
}

std::vector<int> Formulation::allowedRegions(int k) const {
  std::vector<int> cur;
  for (const auto& r : regions)
    if (r.from_stance) cur.push_back(r.index);
  for (int j = 2; j <= k; ++j) cur = successorsOf(cur, j);
  return cur;
}

namespace {

// Convex polygon containing the reachability lens of a left swing foot in the stance frame
// (mirror y for a right one): the two corners where the circles cross and, along each circle's
// arc inside the other, the vertices of a circumscribed polygon (tangents at equal angle steps
// meet at radius r / cos(step / 2)), so the lens lies inside it.
std::vector<Eigen::Vector2d> lensPolygon(const std::array<Circle, 2>& circles) {
  const Circle& c0 = circles[0];
  const Circle& c1 = circles[1];
  const Eigen::Vector2d d = c1.centre - c0.centre;
  const double L = d.norm();
  const double a = (c0.radius * c0.radius - c1.radius * c1.radius + L * L) / (2 * L);
  const double h = std::sqrt(std::max(0.0, c0.radius * c0.radius - a * a));
  const Eigen::Vector2d mid = c0.centre + a * d / L;
  const Eigen::Vector2d perp(-d.y() / L, d.x() / L);
  const std::array<Eigen::Vector2d, 2> corners{mid + h * perp, mid - h * perp};
  std::vector<Eigen::Vector2d> pts(corners.begin(), corners.end());
  constexpr int kPieces = 16;
  for (int i = 0; i < 2; ++i) {
    const Circle& c = circles[static_cast<std::size_t>(i)];
    const Circle& o = circles[static_cast<std::size_t>(1 - i)];
    double t0 = std::atan2(corners[0].y() - c.centre.y(), corners[0].x() - c.centre.x());
    double t1 = std::atan2(corners[1].y() - c.centre.y(), corners[1].x() - c.centre.x());
    if (t1 < t0) t1 += 2 * kPi;
    // The arc inside the other circle is the one whose middle lies inside it.
    const double tm = 0.5 * (t0 + t1);
    if ((c.centre + c.radius * Eigen::Vector2d(std::cos(tm), std::sin(tm)) - o.centre).norm() > o.radius) {
      std::swap(t0, t1);
      t1 += 2 * kPi;
    }
    const double step = (t1 - t0) / kPieces;
    const double r = c.radius / std::cos(0.5 * step);
    for (int k = 0; k < kPieces; ++k) {
      const double t = t0 + (k + 0.5) * step;
      pts.push_back(c.centre + r * Eigen::Vector2d(std::cos(t), std::sin(t)));
    }
  }
  return convexHull(std::move(pts));
}

// Convex polygon containing every world displacement of a swing foot of side `sign` (+1 left,
// -1 right) whose stance yaw lies in [lo, hi]: the lens polygon rotated by yaws at equal steps,
// with each vertex's sweep between two of them covered by the tangents' meeting point.
std::vector<Eigen::Vector2d> rotatedLens(const std::vector<Eigen::Vector2d>& lens, double sign, double lo, double hi) {
  const int steps = std::max(1, static_cast<int>(std::ceil((hi - lo) / 0.05)));
  const double step = (hi - lo) / steps;
  std::vector<Eigen::Vector2d> pts;
  for (int j = 0; j <= 2 * steps; ++j) {
    const double t = lo + 0.5 * step * j;
    const double scale = j % 2 == 1 ? 1.0 / std::cos(0.5 * step) : 1.0;
    const double c = std::cos(t) * scale, s = std::sin(t) * scale;
    for (const auto& p : lens) {
      const Eigen::Vector2d q(p.x(), sign * p.y());
      pts.emplace_back(c * q.x() - s * q.y(), s * q.x() + c * q.y());
    }
  }
  return convexHull(std::move(pts));
}

std::vector<Eigen::Vector2d> minkowskiSum(std::vector<Eigen::Vector2d> A, std::vector<Eigen::Vector2d> B) {
  if (A.size() < 3 || B.size() < 3) {
    std::vector<Eigen::Vector2d> pts;
    pts.reserve(A.size() * B.size());
    for (const auto& a : A)
      for (const auto& b : B) pts.push_back(a + b);
    return convexHull(std::move(pts));
  }
  // Both counter-clockwise and convex: merge their edges by angle, starting from the lowest
  // vertices (linear in the vertex counts).
  auto lowestFirst = [](std::vector<Eigen::Vector2d>& P) {
    const auto it = std::min_element(P.begin(), P.end(), [](const auto& a, const auto& b) { return a.y() < b.y() || (a.y() == b.y() && a.x() < b.x()); });
    std::rotate(P.begin(), it, P.end());
    P.push_back(P[0]);
    P.push_back(P[1]);
  };
  lowestFirst(A);
  lowestFirst(B);
  std::vector<Eigen::Vector2d> out;
  std::size_t i = 0, j = 0;
  while (i < A.size() - 2 || j < B.size() - 2) {
    out.push_back(A[i] + B[j]);
    const Eigen::Vector2d ea = A[i + 1] - A[i], eb = B[j + 1] - B[j];
    const double c = ea.x() * eb.y() - ea.y() * eb.x();
    if (c >= 0 && i < A.size() - 2) ++i;
    if (c <= 0 && j < B.size() - 2) ++j;
  }
  return out;
}

}  // namespace

Formulation buildFormulation(const FootstepProblem& problem, const PlanOptions& options) {
  problem.validate();
  options.robot.validate();
  options.config.validate();
  const PlanningConfig& cfg = options.config;
  const StepLimits& lim = options.robot.step;
  if (!(lim.width_min_m < lim.width_nominal_m && lim.width_nominal_m < lim.width_max_m))
    fail(ErrorCategory::Config, "robot.step: need width_min_m < width_nominal_m < width_max_m for the reachability circles");

  Formulation f;
  f.max_steps = problem.max_steps;
  f.min_steps = problem.min_steps;
  // The foot that moves first: given, or the one on the goal's side of the current stance.
  if (problem.first_side) {
    f.first_side = *problem.first_side;
  } else {
    const Eigen::Vector2d mid = 0.5 * (problem.start_left.position.head<2>() + problem.start_right.position.head<2>());
    const double mean_yaw = problem.start_right.yaw_rad + 0.5 * angleDifference(problem.start_left.yaw_rad, problem.start_right.yaw_rad);
    const Eigen::Vector2d d = problem.goal_xy_yaw.head<2>() - mid;
    const double lateral = -std::sin(mean_yaw) * d.x() + std::cos(mean_yaw) * d.y();
    f.first_side = lateral < -1e-9 ? Side::Right : Side::Left;
  }
  f.stance = f.first_side == Side::Left ? problem.start_right : problem.start_left;
  const Footstep& mover = f.first_side == Side::Left ? problem.start_left : problem.start_right;
  f.stance_yaw = f.stance.yaw_rad;
  f.goal = problem.goal_xy_yaw;
  f.goal.z() = f.stance_yaw + angleDifference(problem.goal_xy_yaw.z(), f.stance_yaw);
  const double mover_yaw = f.stance_yaw + angleDifference(mover.yaw_rad, f.stance_yaw);

  f.width_nominal = lim.width_nominal_m;
  f.yaw_out = lim.yaw_outward_max_rad;
  f.yaw_in = lim.yaw_inward_max_rad;
  f.step_up = lim.step_up_max_m;
  f.step_down = lim.step_down_max_m;

  // Reachability (Deits & Tedrake §III-C): two circles whose intersection (a lens) spans exactly
  // width_min..width_max at the mid forward offset and forward_max / backward_max at the nominal
  // width; the lens lies inside the step-limit box (docs/planner.md).
  const double xc = 0.5 * (lim.forward_max_m - lim.backward_max_m);
  const double half = 0.5 * (lim.forward_max_m + lim.backward_max_m);
  const double d1 = lim.width_nominal_m - lim.width_min_m;
  const double d2 = lim.width_max_m - lim.width_nominal_m;
  const double r1 = (half * half + d1 * d1) / (2 * d1);
  const double r2 = (half * half + d2 * d2) / (2 * d2);
  f.circles[0] = {Eigen::Vector2d(xc, lim.width_min_m + r1), r1};
  f.circles[1] = {Eigen::Vector2d(xc, lim.width_max_m - r2), r2};
  const int sides = cfg.model.polygon_sides;
  f.facet_factor = std::cos(kPi / sides);
  for (int m = 0; m < sides; ++m) f.directions.emplace_back(std::cos(2 * kPi * m / sides), std::sin(2 * kPi * m / sides));

  // Cost weights.
  for (int i = 0; i < 4; ++i) f.step_w(i) = cfg.step_weight * cfg.cost.step_axis_weights[static_cast<std::size_t>(i)];
  f.goal_w = cfg.goal_weight;
  f.goal_yaw_w = cfg.cost.goal_yaw_weight;
  f.reg_w = cfg.cost.rotation_regularisation;
  f.trim_cost = cfg.trim_cost;

  // Regions.
  double ryaw_lo = kInf, ryaw_hi = -kInf;
  for (std::size_t i = 0; i < problem.regions.regions.size(); ++i) {
    const SafeRegion& sr = problem.regions.regions[i];
    RegionInfo ri;
    ri.index = static_cast<int>(f.regions.size());
    ri.id = sr.id;
    ri.A = sr.A;
    ri.b = sr.b;
    ri.plane_a = -sr.plane.normal.x() / sr.plane.normal.z();
    ri.plane_b = -sr.plane.normal.y() / sr.plane.normal.z();
    ri.plane_c = sr.plane.offset / sr.plane.normal.z();
    // Intersect with its yaw interval so the polytope is bounded in yaw.
    Eigen::Matrix<double, Eigen::Dynamic, 3> A(sr.A.rows() + 2, 3);
    Eigen::VectorXd b(sr.b.size() + 2);
    A.topRows(sr.A.rows()) = sr.A;
    b.head(sr.b.size()) = sr.b;
    A.row(sr.A.rows()) << 0, 0, 1;
    A.row(sr.A.rows() + 1) << 0, 0, -1;
    b(sr.b.size()) = sr.yaw_max_rad;
    b(sr.b.size() + 1) = -sr.yaw_min_rad;
    const auto verts = polytopeVertices(A, b);
    bool bounded = verts.size() >= 1;
    double ext = 0;
    for (const auto& v : verts) ext = std::max(ext, v.head<2>().cwiseAbs().maxCoeff());
    // A bounded polytope satisfies A p <= b only near its vertices: probe far points.
    if (bounded) {
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      for (const auto& v : verts) centroid += v;
      centroid /= static_cast<double>(verts.size());
      for (int dir = 0; dir < 8 && bounded; ++dir) {
        const double t = 2 * kPi * dir / 8;
        const Eigen::Vector3d far = centroid + Eigen::Vector3d(std::cos(t), std::sin(t), 0) * (10 * ext + 100);
        if (((A * far - b).array() <= 0).all()) bounded = false;
      }
    }
    if (!bounded) {
      f.warnings.push_back(verts.empty() ? fmt::format("region {} is empty and was ignored", sr.id)
                                         : fmt::format("region {} is unbounded and was ignored", sr.id));
      continue;
    }
    ri.yaw_min = kInf;
    ri.yaw_max = -kInf;
    ri.z_min = kInf;
    ri.z_max = -kInf;
    ri.box_min = Eigen::Vector2d::Constant(kInf);
    ri.box_max = Eigen::Vector2d::Constant(-kInf);
    for (const auto& v : verts) {
      ri.xy_vertices.push_back(v.head<2>());
      ri.yaw_min = std::min(ri.yaw_min, v.z());
      ri.yaw_max = std::max(ri.yaw_max, v.z());
      const double z = ri.plane_a * v.x() + ri.plane_b * v.y() + ri.plane_c;
      ri.z_min = std::min(ri.z_min, z);
      ri.z_max = std::max(ri.z_max, z);
      ri.box_min = ri.box_min.cwiseMin(v.head<2>());
      ri.box_max = ri.box_max.cwiseMax(v.head<2>());
    }
    ri.A = A;
    ri.b = b;
    ryaw_lo = std::min(ryaw_lo, ri.yaw_min);
    ryaw_hi = std::max(ryaw_hi, ri.yaw_max);
    f.regions.push_back(std::move(ri));
  }

  for (auto& r : f.regions) r.xy_hull = convexHull(r.xy_vertices);

  // Current feet outside every region are allowed (they are fixed), but worth a warning.
  for (const Footstep* foot : {&problem.start_left, &problem.start_right}) {
    bool inside = false;
    for (const auto& r : f.regions) {
      const Eigen::Vector3d p(foot->position.x(), foot->position.y(), f.stance_yaw + angleDifference(foot->yaw_rad, f.stance_yaw));
      if (((r.A * p - r.b).array() <= 1e-6).all() &&
          std::abs(r.plane_a * p.x() + r.plane_b * p.y() + r.plane_c - foot->position.z()) <= 0.02)
        inside = true;
    }
    if (!inside) f.warnings.push_back(fmt::format("current {} foot at ({:.3f}, {:.3f}, {:.3f}) is outside every region",
                                                  toString(foot->side), foot->position.x(), foot->position.y(), foot->position.z()));
  }

  // Rotation domain: the span of the current and goal yaws, widened, within the regions' yaws.
  double lo = std::min({f.stance_yaw, mover_yaw, f.goal.z()}) - cfg.model.yaw_padding_rad;
  double hi = std::max({f.stance_yaw, mover_yaw, f.goal.z()}) + cfg.model.yaw_padding_rad;
  if (std::isfinite(ryaw_lo)) {
    lo = std::max(lo, ryaw_lo);
    hi = std::min(hi, ryaw_hi);
    if (lo >= hi) {
      lo = ryaw_lo;
      hi = ryaw_hi;
    }
  }
  if (hi - lo < 1e-3) {
    const double m = 0.5 * (lo + hi);
    lo = m - 5e-4;
    hi = m + 5e-4;
  }
  const int K = cfg.rotation_segments;
  for (int q = 0; q <= K; ++q) f.breaks.push_back(lo + (hi - lo) * q / K);
  double err = 0;
  for (int q = 0; q < K; ++q) {
    const double a = f.breaks[static_cast<std::size_t>(q)], b = f.breaks[static_cast<std::size_t>(q + 1)];
    const double cs = (std::cos(b) - std::cos(a)) / (b - a), ss = (std::sin(b) - std::sin(a)) / (b - a);
    f.cos_line.emplace_back(cs, std::cos(a) - cs * a);
    f.sin_line.emplace_back(ss, std::sin(a) - ss * a);
    // Chord error |(c, s) - (cos, sin)| on a fine grid; the 2% margin covers the grid spacing.
    for (int i = 0; i <= 256; ++i) {
      const double t = a + (b - a) * i / 256.0;
      err = std::max(err, std::hypot(cs * t + f.cos_line.back().y() - std::cos(t), ss * t + f.sin_line.back().y() - std::sin(t)));
    }
  }
  f.rotation_error = 1.02 * err + 1e-12;
  for (const auto& c : f.circles)
    if (c.radius - f.rotation_error * c.centre.norm() <= 0.05 * c.radius)
      fail(ErrorCategory::Config, "planning.rotation_segments={} is too coarse for yaw range [{:.3f}, {:.3f}] rad", K, lo, hi);
  f.cos_hull.resize(static_cast<std::size_t>(K * K));
  f.sin_hull.resize(static_cast<std::size_t>(K * K));
  for (int a = 0; a < K; ++a)
    for (int b = a; b < K; ++b) {
      std::vector<Eigen::Vector2d> pc, ps;
      for (int q = a; q <= b + 1; ++q) {
        const double t = f.breaks[static_cast<std::size_t>(q)];
        pc.emplace_back(t, std::cos(t));
        ps.emplace_back(t, std::sin(t));
      }
      f.cos_hull[static_cast<std::size_t>(a * K + b)] = hullRows(pc);
      f.sin_hull[static_cast<std::size_t>(a * K + b)] = hullRows(ps);
    }

  // Which region can follow which, by the side of the foot that steps: some point of the next
  // region must lie in some point of this region plus the reachability lens rotated by a yaw
  // this region allows (a convex superset of the model's reach, which lies inside the true lens:
  // docs/planner.md), and the heights must be compatible. A relaxation of the step constraints,
  // so no feasible plan is cut; it narrows the regions each step may use and the hulls over them.
  const std::vector<Eigen::Vector2d> lens = lensPolygon(f.circles);
  constexpr double kReachTol = 1e-4;
  {
    const double sign = f.first_side == Side::Left ? 1.0 : -1.0;
    const auto reach = rotatedLens(lens, sign, f.stance_yaw, f.stance_yaw);
    std::vector<Eigen::Vector2d> from;
    for (const auto& p : reach) from.push_back(p + f.stance.position.head<2>());
    for (auto& r : f.regions) {
      const bool near = polygonDistance(from, r.xy_hull) <= kReachTol;
      const bool height = r.z_max >= f.stance.position.z() - f.step_down - 1e-9 && r.z_min <= f.stance.position.z() + f.step_up + 1e-9;
      r.from_stance = near && height;
    }
  }
  std::map<std::tuple<double, double, int>, std::vector<Eigen::Vector2d>> lens_cache;
  for (auto& from : f.regions) {
    // The predecessor's yaw lies in its region's yaw range and in the rotation domain.
    const double lo = std::max(from.yaw_min, f.breaks.front()), hi = std::min(from.yaw_max, f.breaks.back());
    if (lo > hi) continue;
    for (int side = 0; side < 2; ++side) {
      auto& swept = lens_cache[{lo, hi, side}];
      if (swept.empty()) swept = rotatedLens(lens, side == 0 ? 1.0 : -1.0, lo, hi);
      const auto reach = minkowskiSum(from.xy_hull, swept);
      Eigen::Vector2d lo_box = Eigen::Vector2d::Constant(kInf), hi_box = Eigen::Vector2d::Constant(-kInf);
      for (const auto& p : reach) {
        lo_box = lo_box.cwiseMin(p);
        hi_box = hi_box.cwiseMax(p);
      }
      for (auto& r : f.regions) {
        const bool height = r.z_max >= from.z_min - f.step_down - 1e-9 && r.z_min <= from.z_max + f.step_up + 1e-9;
        // Bounding boxes apart: no need for the polygon distance.
        const bool boxes = (r.box_min.array() <= hi_box.array() + kReachTol).all() && (r.box_max.array() >= lo_box.array() - kReachTol).all();
        if (height && boxes && polygonDistance(reach, r.xy_hull) <= kReachTol) {
          from.successors[static_cast<std::size_t>(side)].push_back(r.index);
          r.predecessors[static_cast<std::size_t>(side)].push_back(from.index);
        }
      }
    }
  }

  return f;
}

// --- shared rows and cost terms --------------------------------------------------------------

namespace {

// Adds coef * (variable `var` of step k), folding the stance foot (k = 0) into the constant.
void addVar(const Formulation& f, StepExpr& e, int k, StepVar var, double coef) {
  if (k >= 1) {
    e.add(k, var, coef);
    return;
  }
  double value = 0;
  switch (var) {
    case StepVar::X: value = f.stance.position.x(); break;
    case StepVar::Y: value = f.stance.position.y(); break;
    case StepVar::Z: value = f.stance.position.z(); break;
    case StepVar::Yaw: value = f.stance_yaw; break;
    case StepVar::C: value = std::cos(f.stance_yaw); break;  // the stance foot's exact rotation
    case StepVar::S: value = std::sin(f.stance_yaw); break;
  }
  e.constant += coef * value;
}

// var_k - var_{k-1}
StepExpr change(const Formulation& f, int k, StepVar var) {
  StepExpr e;
  addVar(f, e, k, var, 1.0);
  addVar(f, e, k - 1, var, -1.0);
  return e;
}

StepRow lessEqual(StepExpr e, double rhs) {
  e.constant -= rhs;
  return StepRow{std::move(e), false};
}

}  // namespace

std::vector<StepRow> stepRows(const Formulation& f, int k) {
  std::vector<StepRow> rows;
  // Reachability: for each circle (centre a in the stance frame) and facet normal u,
  // u . (p_k - p_{k-1} - R(c, s) a) <= (r - eps |a|) cos(pi / sides). With the stance foot's
  // exact rotation (k = 1) eps = 0.
  const double eps = k == 1 ? 0.0 : f.rotation_error;
  const double th_lo = k == 1 ? f.stance_yaw : f.breaks.front(), th_hi = k == 1 ? f.stance_yaw : f.breaks.back();
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector2d a = f.circleCentre(k, i);
    const double rad = f.circles[static_cast<std::size_t>(i)].radius - eps * a.norm();
    const double rho = rad * f.facet_factor;
    // A facet can be dropped when the other circle's polygon lies inside it for every stance
    // yaw the predecessor may take: max over yaw of u . R(yaw) (a_j - a_i) plus the other
    // radius and the rotation error stays below the facet's offset.
    const Eigen::Vector2d aj = f.circleCentre(k, 1 - i);
    const double rad_j = f.circles[static_cast<std::size_t>(1 - i)].radius - eps * aj.norm();
    const Eigen::Vector2d v = aj - a;
    for (const auto& u : f.directions) {
      const double phi = std::atan2(u.y(), u.x()) - std::atan2(v.y(), v.x());
      auto proj = [&](double th) { return v.norm() * std::cos(th - phi); };
      double best = std::max(proj(th_lo), proj(th_hi));
      const double m = std::ceil((th_lo - phi) / (2 * kPi));
      if (phi + 2 * kPi * m <= th_hi) best = v.norm();
      if (best + eps * v.norm() + rad_j <= rho - 1e-9) continue;
      // R(c, s) a = (c a_x - s a_y, s a_x + c a_y): u . R a = c (u.a) + s (u_y a_x - u_x a_y)
      StepExpr e;
      addVar(f, e, k, StepVar::X, u.x());
      addVar(f, e, k - 1, StepVar::X, -u.x());
      addVar(f, e, k, StepVar::Y, u.y());
      addVar(f, e, k - 1, StepVar::Y, -u.y());
      addVar(f, e, k - 1, StepVar::C, -(u.x() * a.x() + u.y() * a.y()));
      addVar(f, e, k - 1, StepVar::S, -(u.y() * a.x() - u.x() * a.y()));
      rows.push_back(lessEqual(std::move(e), rho));
    }
  }
  const auto [ylo, yhi] = f.yawWindow(k);
  StepExpr dyaw = change(f, k, StepVar::Yaw);
  rows.push_back(lessEqual(dyaw, yhi));
  for (auto& t : dyaw.terms) t.coef = -t.coef;
  dyaw.constant = -dyaw.constant;
  rows.push_back(lessEqual(dyaw, -ylo));
  StepExpr dz = change(f, k, StepVar::Z);
  rows.push_back(lessEqual(dz, f.step_up));
  for (auto& t : dz.terms) t.coef = -t.coef;
  dz.constant = -dz.constant;
  rows.push_back(lessEqual(dz, f.step_down));
  return rows;
}

std::vector<StepRow> regionRows(const Formulation& f, int k, int r) {
  const RegionInfo& R = f.regions[static_cast<std::size_t>(r)];
  std::vector<StepRow> rows;
  for (int i = 0; i < R.A.rows(); ++i) {
    StepExpr e;
    e.add(k, StepVar::X, R.A(i, 0));
    e.add(k, StepVar::Y, R.A(i, 1));
    e.add(k, StepVar::Yaw, R.A(i, 2));
    rows.push_back(lessEqual(std::move(e), R.b(i)));
  }
  StepExpr plane;
  plane.add(k, StepVar::Z, 1.0);
  plane.add(k, StepVar::X, -R.plane_a);
  plane.add(k, StepVar::Y, -R.plane_b);
  plane.constant = -R.plane_c;
  rows.push_back(StepRow{std::move(plane), true});
  return rows;
}

std::vector<StepRow> regionHullRows(const Formulation& f, int k, const std::vector<int>& allowed) {
  std::vector<Eigen::Vector2d> pts;
  double ylo = kInf, yhi = -kInf, zlo = kInf, zhi = -kInf;
  for (int r : allowed) {
    const RegionInfo& R = f.regions[static_cast<std::size_t>(r)];
    pts.insert(pts.end(), R.xy_vertices.begin(), R.xy_vertices.end());
    ylo = std::min(ylo, R.yaw_min);
    yhi = std::max(yhi, R.yaw_max);
    zlo = std::min(zlo, R.z_min);
    zhi = std::max(zhi, R.z_max);
  }
  const Halfplanes hp = hullRows(std::move(pts));
  std::vector<StepRow> rows;
  for (int i = 0; i < hp.N.rows(); ++i) {
    StepExpr e;
    e.add(k, StepVar::X, hp.N(i, 0));
    e.add(k, StepVar::Y, hp.N(i, 1));
    rows.push_back(lessEqual(std::move(e), hp.h(i)));
  }
  rows.push_back(lessEqual(StepExpr{{{k, StepVar::Yaw, 1.0}}, 0.0}, yhi));
  rows.push_back(lessEqual(StepExpr{{{k, StepVar::Yaw, -1.0}}, 0.0}, -ylo));
  rows.push_back(lessEqual(StepExpr{{{k, StepVar::Z, 1.0}}, 0.0}, zhi));
  rows.push_back(lessEqual(StepExpr{{{k, StepVar::Z, -1.0}}, 0.0}, -zlo));
  return rows;
}

std::vector<StepRow> segmentRows(const Formulation& f, int k, int q) {
  std::vector<StepRow> rows;
  rows.push_back(lessEqual(StepExpr{{{k, StepVar::Yaw, 1.0}}, 0.0}, f.breaks[static_cast<std::size_t>(q + 1)]));
  rows.push_back(lessEqual(StepExpr{{{k, StepVar::Yaw, -1.0}}, 0.0}, -f.breaks[static_cast<std::size_t>(q)]));
  const auto& cl = f.cos_line[static_cast<std::size_t>(q)];
  const auto& sl = f.sin_line[static_cast<std::size_t>(q)];
  rows.push_back(StepRow{StepExpr{{{k, StepVar::C, 1.0}, {k, StepVar::Yaw, -cl.x()}}, -cl.y()}, true});
  rows.push_back(StepRow{StepExpr{{{k, StepVar::S, 1.0}, {k, StepVar::Yaw, -sl.x()}}, -sl.y()}, true});
  return rows;
}

std::vector<StepRow> segmentHullRows(const Formulation& f, int k, int lo, int hi) {
  if (lo == hi) return segmentRows(f, k, lo);
  std::vector<StepRow> rows;
  rows.push_back(lessEqual(StepExpr{{{k, StepVar::Yaw, 1.0}}, 0.0}, f.breaks[static_cast<std::size_t>(hi + 1)]));
  rows.push_back(lessEqual(StepExpr{{{k, StepVar::Yaw, -1.0}}, 0.0}, -f.breaks[static_cast<std::size_t>(lo)]));
  const Halfplanes& hc = f.cosHull(lo, hi);
  for (int i = 0; i < hc.N.rows(); ++i)
    rows.push_back(lessEqual(StepExpr{{{k, StepVar::Yaw, hc.N(i, 0)}, {k, StepVar::C, hc.N(i, 1)}}, 0.0}, hc.h(i)));
  const Halfplanes& hs = f.sinHull(lo, hi);
  for (int i = 0; i < hs.N.rows(); ++i)
    rows.push_back(lessEqual(StepExpr{{{k, StepVar::Yaw, hs.N(i, 0)}, {k, StepVar::S, hs.N(i, 1)}}, 0.0}, hs.h(i)));
  return rows;
}

std::vector<CostSquare> stepCost(const Formulation& f, int k) {
  const double oy = f.lateralSign(k) * f.width_nominal;
  // Displacement from the nominal stance: p_k - p_{k-1} - R(yaw_{k-1}) [0, oy].
  StepExpr ex = change(f, k, StepVar::X);
  addVar(f, ex, k - 1, StepVar::S, oy);
  StepExpr ey = change(f, k, StepVar::Y);
  addVar(f, ey, k - 1, StepVar::C, -oy);
  return {{f.step_w(0), std::move(ex)},
          {f.step_w(1), std::move(ey)},
          {f.step_w(2), change(f, k, StepVar::Z)},
          {f.step_w(3), change(f, k, StepVar::Yaw)}};
}

std::vector<CostSquare> goalCost(const Formulation& f, int k, Side side) {
  const Eigen::Vector2d t = f.goalTarget(side);
  return {{f.goal_w, StepExpr{{{k, StepVar::X, 1.0}}, -t.x()}},
          {f.goal_w, StepExpr{{{k, StepVar::Y, 1.0}}, -t.y()}},
          {f.goal_w * f.goal_yaw_w, StepExpr{{{k, StepVar::Yaw, 1.0}}, -f.goal.z()}}};
}

double stanceGoalCost(const Formulation& f) {
  const Eigen::Vector2d t = f.goalTarget(f.stance.side);
  const double dx = f.stance.position.x() - t.x(), dy = f.stance.position.y() - t.y(), dyaw = f.stance_yaw - f.goal.z();
  return f.goal_w * (dx * dx + dy * dy + f.goal_yaw_w * dyaw * dyaw);
}

std::vector<CostSquare> rotationRegularisation(const Formulation& f, int k) {
  return {{f.reg_w, StepExpr{{{k, StepVar::C, 1.0}}, 0.0}}, {f.reg_w, StepExpr{{{k, StepVar::S, 1.0}}, 0.0}}};
}

// --- dense forms for the n-step subproblem -------------------------------------------------------

namespace {
void addSquare(Objective& o, const Layout& L, const CostSquare& sq) {
  const double w = sq.weight;
  const double c = sq.expr.constant;
  for (const auto& ti : sq.expr.terms) {
    const int i = L.col(ti.step, ti.var);
    o.g(i) += 2 * w * c * ti.coef;
    for (const auto& tj : sq.expr.terms) o.H(i, L.col(tj.step, tj.var)) += 2 * w * ti.coef * tj.coef;
  }
  o.constant += w * c * c;
}
}  // namespace

Objective buildObjective(const Formulation& f, int n) {
  const Layout L{n};
  Objective o;
  o.H = Eigen::MatrixXd::Zero(L.size(), L.size());
  o.g = Eigen::VectorXd::Zero(L.size());
  for (int k = 1; k <= n; ++k) {
    for (const auto& sq : stepCost(f, k)) addSquare(o, L, sq);
    if (k < n)
      for (const auto& sq : rotationRegularisation(f, k)) addSquare(o, L, sq);
  }
  // Terminal cost on the last two feet (the stance foot when only one step is taken).
  for (int k = n - 1; k <= n; ++k) {
    if (k >= 1)
      for (const auto& sq : goalCost(f, k, f.sideOf(k))) addSquare(o, L, sq);
    else
      o.constant += stanceGoalCost(f);
  }
  o.constant += f.trim_cost * n;
  return o;
}

Eigen::VectorXd& RowSet::addEq(double rhs) {
  eq_rows.emplace_back(Eigen::VectorXd::Zero(cols));
  eq_rhs.push_back(rhs);
  return eq_rows.back();
}

Eigen::VectorXd& RowSet::addIn(double rhs) {
  in_rows.emplace_back(Eigen::VectorXd::Zero(cols));
  in_rhs.push_back(rhs);
  return in_rows.back();
}

void RowSet::append(const RowSet& o) {
  eq_rows.insert(eq_rows.end(), o.eq_rows.begin(), o.eq_rows.end());
  in_rows.insert(in_rows.end(), o.in_rows.begin(), o.in_rows.end());
  eq_rhs.insert(eq_rhs.end(), o.eq_rhs.begin(), o.eq_rhs.end());
  in_rhs.insert(in_rhs.end(), o.in_rhs.begin(), o.in_rhs.end());
}

void RowSet::add(const Layout& L, const std::vector<StepRow>& rows) {
  for (const StepRow& r : rows) {
    Eigen::VectorXd& row = r.equality ? addEq(-r.expr.constant) : addIn(-r.expr.constant);
    for (const auto& t : r.expr.terms) row(L.col(t.step, t.var)) += t.coef;
  }
}

void RowSet::toMatrices(Eigen::MatrixXd& Aeq, Eigen::VectorXd& beq, Eigen::MatrixXd& Ain, Eigen::VectorXd& bin) const {
  Aeq.resize(static_cast<Eigen::Index>(eq_rows.size()), cols);
  beq.resize(static_cast<Eigen::Index>(eq_rows.size()));
  for (std::size_t i = 0; i < eq_rows.size(); ++i) {
    Aeq.row(static_cast<Eigen::Index>(i)) = eq_rows[i].transpose();
    beq(static_cast<Eigen::Index>(i)) = eq_rhs[i];
  }
  Ain.resize(static_cast<Eigen::Index>(in_rows.size()), cols);
  bin.resize(static_cast<Eigen::Index>(in_rows.size()));
  for (std::size_t i = 0; i < in_rows.size(); ++i) {
    Ain.row(static_cast<Eigen::Index>(i)) = in_rows[i].transpose();
    bin(static_cast<Eigen::Index>(i)) = in_rhs[i];
  }
}

RowSet buildStaticRows(const Formulation& f, int n) {
  const Layout L{n};
  RowSet rows;
  rows.cols = L.size();
  for (int k = 1; k <= n; ++k) rows.add(L, stepRows(f, k));
  return rows;
}

void addRegionRows(const Formulation& f, const Layout& L, int k, int r, RowSet& rows) { rows.add(L, regionRows(f, k, r)); }

void addRegionHullRows(const Formulation& f, const Layout& L, int k, const std::vector<int>& allowed, RowSet& rows) {
  rows.add(L, regionHullRows(f, k, allowed));
}

void addSegmentRows(const Formulation& f, const Layout& L, int k, int lo, int hi, RowSet& rows) {
  rows.add(L, segmentHullRows(f, k, lo, hi));
}

std::vector<Footstep> extractSteps(const Formulation& f, int n, const Eigen::VectorXd& v,
                                   const std::vector<int>& region_of_step) {
  const Layout L{n};
  std::vector<Footstep> steps;
  for (int k = 1; k <= n; ++k) {
    const RegionInfo& R = f.regions[static_cast<std::size_t>(region_of_step[static_cast<std::size_t>(k - 1)])];
    Footstep s;
    s.side = f.sideOf(k);
    s.position = Eigen::Vector3d(v(L.x(k)), v(L.y(k)), 0.0);
    s.position.z() = R.plane_a * s.position.x() + R.plane_b * s.position.y() + R.plane_c;
    s.yaw_rad = v(L.yaw(k));
    s.normal = Eigen::Vector3d(-R.plane_a, -R.plane_b, 1.0).normalized();
    s.region_id = R.id;
    steps.push_back(s);
  }
  return steps;
}

std::optional<double> modelCost(const Formulation& f, const std::vector<Footstep>& steps, double tol, std::string* reason) {
  auto bad = [&](std::string msg) -> std::optional<double> {
    if (reason) *reason = std::move(msg);
    return std::nullopt;
  };
  const int n = static_cast<int>(steps.size());
  if (n < f.min_steps || n > f.max_steps) return bad(fmt::format("plan has {} steps (allowed {}..{})", n, f.min_steps, f.max_steps));
  const Layout L{n};
  Eigen::VectorXd v = Eigen::VectorXd::Zero(L.size());
  for (int k = 1; k <= n; ++k) {
    const Footstep& s = steps[static_cast<std::size_t>(k - 1)];
    if (s.side != f.sideOf(k)) return bad(fmt::format("step {} is {} but the model expects {}", k, toString(s.side), toString(f.sideOf(k))));
    if (!s.position.allFinite() || !std::isfinite(s.yaw_rad)) return bad(fmt::format("step {} is not finite", k));
    v(L.x(k)) = s.position.x();
    v(L.y(k)) = s.position.y();
    v(L.z(k)) = s.position.z();
    v(L.yaw(k)) = s.yaw_rad;
    if (k < n) {
      const Eigen::Vector2d cs = f.chordCosSin(s.yaw_rad);
      v(L.c(k)) = cs.x();
      v(L.s(k)) = cs.y();
    }
  }
  RowSet rows = buildStaticRows(f, n);
  for (int k = 1; k <= n; ++k) {
    const Footstep& s = steps[static_cast<std::size_t>(k - 1)];
    int r = -1;
    for (const auto& R : f.regions)
      if (R.id == s.region_id) r = R.index;
    if (r < 0) return bad(fmt::format("step {} names region {}, which the model does not use", k, s.region_id));
    addRegionRows(f, L, k, r, rows);
    if (k < n) {
      if (s.yaw_rad < f.breaks.front() - tol || s.yaw_rad > f.breaks.back() + tol)
        return bad(fmt::format("step {} yaw {:.4f} is outside the rotation domain", k, s.yaw_rad));
      const int q = f.segmentOf(s.yaw_rad);
      addSegmentRows(f, L, k, q, q, rows);
    }
  }
  for (std::size_t i = 0; i < rows.in_rows.size(); ++i)
    if (rows.in_rows[i].dot(v) > rows.in_rhs[i] + tol) return bad(fmt::format("inequality {} violated by {:.3g}", i, rows.in_rows[i].dot(v) - rows.in_rhs[i]));
  for (std::size_t i = 0; i < rows.eq_rows.size(); ++i)
    if (std::abs(rows.eq_rows[i].dot(v) - rows.eq_rhs[i]) > tol) return bad(fmt::format("equality {} violated by {:.3g}", i, rows.eq_rows[i].dot(v) - rows.eq_rhs[i]));
  const Objective o = buildObjective(f, n);
  return 0.5 * v.dot(o.H * v) + o.g.dot(v) + o.constant;
}

}  // namespace footfall::planning::detail
