#include "minlp_model.hpp"

#include <algorithm>
#include <cmath>

#include "footfall/core/angles.hpp"

namespace footfall::planning::detail {

int MinlpModel::addVariable(double lo, double hi, bool is_binary) {
  lower.push_back(lo);
  upper.push_back(hi);
  binary.push_back(is_binary ? 1 : 0);
  return static_cast<int>(lower.size()) - 1;
}

void MinlpModel::addRow(SparseLin lin, double lo, double hi) {
  lo -= lin.constant;
  hi -= lin.constant;
  lin.constant = 0;
  rows.push_back(std::move(lin));
  row_lo.push_back(lo);
  row_hi.push_back(hi);
}

double MinlpModel::objective(const std::vector<double>& v) const {
  double f = constant;
  for (const auto& [w, lin] : squares) {
    double e = lin.constant;
    for (const auto& [i, a] : lin.terms) e += a * v[static_cast<std::size_t>(i)];
    f += w * e * e;
  }
  for (const auto& [i, a] : linear) f += a * v[static_cast<std::size_t>(i)];
  return f;
}

namespace {
constexpr double kInf = 1e20;

// Linear expressions of step k's predecessor (stance constants for k = 1).
struct PredLin {
  SparseLin x, y, z, yaw, c, s;
};
PredLin pred(const Formulation& f, const MinlpModel& m, int k) {
  PredLin p;
  if (k == 1) {
    p.x.constant = f.stance.position.x();
    p.y.constant = f.stance.position.y();
    p.z.constant = f.stance.position.z();
    p.yaw.constant = f.stance_yaw;
    p.c.constant = std::cos(f.stance_yaw);
    p.s.constant = std::sin(f.stance_yaw);
  } else {
    p.x.terms = {{m.x(k - 1), 1}};
    p.y.terms = {{m.y(k - 1), 1}};
    p.z.terms = {{m.z(k - 1), 1}};
    p.yaw.terms = {{m.yaw(k - 1), 1}};
    p.c.terms = {{m.c(k - 1), 1}};
    p.s.terms = {{m.s(k - 1), 1}};
  }
  return p;
}
void add(SparseLin& dst, const SparseLin& src, double scale) {
  for (const auto& [i, a] : src.terms) dst.terms.emplace_back(i, scale * a);
  dst.constant += scale * src.constant;
}
SparseLin var(int i, double a = 1.0) { return SparseLin{{{i, a}}, 0.0}; }
}  // namespace

MinlpModel buildMinlp(const Formulation& f) {
  MinlpModel m;
  m.M = f.max_steps;
  m.R = static_cast<int>(f.regions.size());
  m.K = f.segments();
  // Bounding box of everything, for variable bounds and big-M constants.
  Eigen::Vector2d lo = f.stance.position.head<2>(), hi = lo;
  lo = lo.cwiseMin(f.goal.head<2>());
  hi = hi.cwiseMax(f.goal.head<2>());
  double zlo = f.stance.position.z(), zhi = zlo;
  for (const auto& r : f.regions) {
    lo = lo.cwiseMin(r.box_min);
    hi = hi.cwiseMax(r.box_max);
    zlo = std::min(zlo, r.z_min);
    zhi = std::max(zhi, r.z_max);
  }
  lo -= Eigen::Vector2d::Constant(1.0);
  hi += Eigen::Vector2d::Constant(1.0);
  zlo -= 1.0;
  zhi += 1.0;
  const double ylo = std::min(f.breaks.front(), f.stance_yaw) - kPi, yhi = std::max(f.breaks.back(), f.stance_yaw) + kPi;
  const double span = std::max({hi.x() - lo.x(), hi.y() - lo.y(), zhi - zlo, yhi - ylo});
  const double bigM = 4 * span + 4;

  for (int k = 1; k <= m.M; ++k) {
    m.addVariable(lo.x(), hi.x(), false);
    m.addVariable(lo.y(), hi.y(), false);
    m.addVariable(zlo, zhi, false);
    m.addVariable(ylo, yhi, false);
    m.addVariable(-1.5, 1.5, false);
    m.addVariable(-1.5, 1.5, false);
    for (int a = 0; a < 4; ++a) m.addVariable(-bigM, bigM, false);
  }
  for (int k = 1; k <= m.M; ++k)
    for (int r = 0; r < m.R; ++r) m.addVariable(0, 1, true);
  for (int k = 1; k <= m.M; ++k)
    for (int q = 0; q < m.K; ++q) m.addVariable(0, k < m.M ? 1 : 0, true);
  for (int k = 1; k <= m.M; ++k) m.addVariable(0, k == 1 ? 0 : 1, true);  // at least one step

  for (int k = 1; k <= m.M; ++k) {
    const PredLin p = pred(f, m, k);
    const int t = m.trim(k);
    // Reachability rows (as in buildStaticRows), relaxed for trimmed steps.
    const double eps = k == 1 ? 0.0 : f.rotation_error;
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector2d a = f.circleCentre(k, i);
      const double rho = (f.circles[static_cast<std::size_t>(i)].radius - eps * a.norm()) * f.facet_factor;
      for (const auto& u : f.directions) {
        SparseLin e = var(m.x(k), u.x());
        e.terms.emplace_back(m.y(k), u.y());
        add(e, p.x, -u.x());
        add(e, p.y, -u.y());
        add(e, p.c, -(u.x() * a.x() + u.y() * a.y()));
        add(e, p.s, -(u.y() * a.x() - u.x() * a.y()));
        e.terms.emplace_back(t, -bigM);
        m.addRow(e, -kInf, rho);
      }
    }
    const auto [wlo, whi] = f.yawWindow(k);
    SparseLin dyaw = var(m.yaw(k));
    add(dyaw, p.yaw, -1);
    SparseLin dz = var(m.z(k));
    add(dz, p.z, -1);
    for (auto [lin, l, h] : {std::tuple{dyaw, wlo, whi}, std::tuple{dz, -f.step_down, f.step_up}}) {
      SparseLin up = lin;
      up.terms.emplace_back(t, -bigM);
      m.addRow(up, -kInf, h);
      SparseLin dn = lin;
      dn.terms.emplace_back(t, bigM);
      m.addRow(dn, l, kInf);
    }
    // Displacement from the nominal stance, e = p_k - p_{k-1} - R(yaw_{k-1}) [0, oy] (free when trimmed).
    const double oy = f.lateralSign(k) * f.width_nominal;
    SparseLin ex = var(m.x(k));
    add(ex, p.x, -1);
    add(ex, p.s, oy);
    SparseLin ey = var(m.y(k));
    add(ey, p.y, -1);
    add(ey, p.c, -oy);
    const SparseLin disp[4] = {ex, ey, dz, dyaw};
    for (int a = 0; a < 4; ++a) {
      SparseLin d = var(m.e(k, a));
      add(d, disp[a], -1);
      SparseLin up = d;
      up.terms.emplace_back(t, -bigM);
      m.addRow(up, -kInf, 0);
      SparseLin dn = d;
      dn.terms.emplace_back(t, bigM);
      m.addRow(dn, 0, kInf);
      m.squares.emplace_back(f.step_w(a), var(m.e(k, a)));
    }
    // Exactly one region unless trimmed.
    SparseLin one;
    for (int r = 0; r < m.R; ++r) one.terms.emplace_back(m.region(k, r), 1);
    one.terms.emplace_back(t, 1);
    m.addRow(one, 1, 1);
    for (int r = 0; r < m.R; ++r) {
      const RegionInfo& R = f.regions[static_cast<std::size_t>(r)];
      const int h = m.region(k, r);
      for (int i = 0; i < R.A.rows(); ++i) {
        // big-M from the variable box: the row's largest value over it.
        double mrow = -R.b(i);
        mrow += std::max(R.A(i, 0) * lo.x(), R.A(i, 0) * hi.x()) + std::max(R.A(i, 1) * lo.y(), R.A(i, 1) * hi.y()) +
                std::max(R.A(i, 2) * ylo, R.A(i, 2) * yhi);
        mrow = std::max(mrow, 0.0) + 1.0;
        SparseLin row{{{m.x(k), R.A(i, 0)}, {m.y(k), R.A(i, 1)}, {m.yaw(k), R.A(i, 2)}, {h, mrow}}, 0};
        m.addRow(row, -kInf, R.b(i) + mrow);
      }
      SparseLin plane{{{m.z(k), 1}, {m.x(k), -R.plane_a}, {m.y(k), -R.plane_b}}, -R.plane_c};
      SparseLin up = plane;
      up.terms.emplace_back(h, bigM);
      m.addRow(up, -kInf, bigM);
      SparseLin dn = plane;
      dn.terms.emplace_back(h, -bigM);
      m.addRow(dn, -bigM, kInf);
    }
    // Rotation segment of step k (used by step k + 1; free when k + 1 is trimmed).
    if (k < m.M) {
      const int tn = m.trim(k + 1);
      SparseLin one_seg;
      for (int q = 0; q < m.K; ++q) one_seg.terms.emplace_back(m.segment(k, q), 1);
      m.addRow(one_seg, 1, 1);
      for (int q = 0; q < m.K; ++q) {
        const int sq = m.segment(k, q);
        // yaw >= break_q - M (1 - sigma + t_{k+1}); yaw <= break_{q+1} + M (1 - sigma + t_{k+1})
        m.addRow(SparseLin{{{m.yaw(k), 1}, {sq, -bigM}, {tn, bigM}}, 0}, f.breaks[static_cast<std::size_t>(q)] - bigM, kInf);
        m.addRow(SparseLin{{{m.yaw(k), 1}, {sq, bigM}, {tn, -bigM}}, 0}, -kInf, f.breaks[static_cast<std::size_t>(q + 1)] + bigM);
        const std::pair<int, Eigen::Vector2d> lines[2] = {{m.c(k), f.cos_line[static_cast<std::size_t>(q)]},
                                                          {m.s(k), f.sin_line[static_cast<std::size_t>(q)]}};
        for (const auto& [vi, line] : lines) {
          // |aux - (slope yaw + intercept)| <= M (1 - sigma + t_{k+1})
          m.addRow(SparseLin{{{vi, 1}, {m.yaw(k), -line.x()}, {sq, bigM}, {tn, -bigM}}, -line.y()}, -kInf, bigM);
          m.addRow(SparseLin{{{vi, 1}, {m.yaw(k), -line.x()}, {sq, -bigM}, {tn, bigM}}, -line.y()}, -bigM, kInf);
        }
      }
      m.squares.emplace_back(f.reg_w, var(m.c(k)));
      m.squares.emplace_back(f.reg_w, var(m.s(k)));
      // Trimming is monotone: once trimmed, every later step is.
      m.addRow(SparseLin{{{m.trim(k), 1}, {m.trim(k + 1), -1}}, 0}, -kInf, 0);
    }
    // A trimmed step repeats the same foot's previous pose: |p_k - p_{k-2}| <= M (1 - t_k).
    if (k >= 2) {
      const SparseLin prev2[4] = {
          k >= 3 ? var(m.x(k - 2)) : SparseLin{{}, f.stance.position.x()},
          k >= 3 ? var(m.y(k - 2)) : SparseLin{{}, f.stance.position.y()},
          k >= 3 ? var(m.z(k - 2)) : SparseLin{{}, f.stance.position.z()},
          k >= 3 ? var(m.yaw(k - 2)) : SparseLin{{}, f.stance_yaw}};
      const int cur[4] = {m.x(k), m.y(k), m.z(k), m.yaw(k)};
      for (int a = 0; a < 4; ++a) {
        SparseLin d = var(cur[a]);
        add(d, prev2[a], -1);
        SparseLin up = d;
        up.terms.emplace_back(t, bigM);
        m.addRow(up, -kInf, bigM);
        SparseLin dn = d;
        dn.terms.emplace_back(t, -bigM);
        m.addRow(dn, -bigM, kInf);
      }
    }
    m.linear.emplace_back(t, -f.trim_cost);
  }
  m.constant += f.trim_cost * m.M;
  // Terminal cost on the last two steps (copies of the last real step of each side).
  for (int k = m.M - 1; k <= m.M; ++k) {
    const Side side = k >= 1 ? f.sideOf(k) : opposite(f.first_side);
    const Eigen::Vector2d tg = f.goalTarget(side);
    if (k >= 1) {
      m.squares.emplace_back(f.goal_w, SparseLin{{{m.x(k), 1}}, -tg.x()});
      m.squares.emplace_back(f.goal_w, SparseLin{{{m.y(k), 1}}, -tg.y()});
      m.squares.emplace_back(f.goal_w * f.goal_yaw_w, SparseLin{{{m.yaw(k), 1}}, -f.goal.z()});
    } else {
      const double dx = f.stance.position.x() - tg.x(), dy = f.stance.position.y() - tg.y(), dyaw = f.stance_yaw - f.goal.z();
      m.constant += f.goal_w * (dx * dx + dy * dy + f.goal_yaw_w * dyaw * dyaw);
    }
  }
  return m;
}

std::vector<Footstep> minlpSteps(const Formulation& f, const MinlpModel& m, const std::vector<double>& v) {
  std::vector<Footstep> steps;
  for (int k = 1; k <= m.M; ++k) {
    if (v[static_cast<std::size_t>(m.trim(k))] > 0.5) break;
    int best = 0;
    for (int r = 1; r < m.R; ++r)
      if (v[static_cast<std::size_t>(m.region(k, r))] > v[static_cast<std::size_t>(m.region(k, best))]) best = r;
    const RegionInfo& R = f.regions[static_cast<std::size_t>(best)];
    Footstep s;
    s.side = f.sideOf(k);
    s.position.x() = v[static_cast<std::size_t>(m.x(k))];
    s.position.y() = v[static_cast<std::size_t>(m.y(k))];
    s.position.z() = R.plane_a * s.position.x() + R.plane_b * s.position.y() + R.plane_c;
    s.yaw_rad = v[static_cast<std::size_t>(m.yaw(k))];
    s.normal = Eigen::Vector3d(-R.plane_a, -R.plane_b, 1.0).normalized();
    s.region_id = R.id;
    steps.push_back(s);
  }
  return steps;
}

}  // namespace footfall::planning::detail
