#include "minlp_model.hpp"

#include <algorithm>
#include <cmath>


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
constexpr double kBoundInfinity = 1e20;

SparseLin var(int i, double a = 1.0) { return SparseLin{{{i, a}}, 0.0}; }

// The shared model rows over the full model's variables, with each row relaxed by a big-M
// computed from the variable box (the row's largest value over it), so that the relaxation is as
// tight as the box allows.
class Builder {
 public:
  explicit Builder(MinlpModel& m) : m_(m) {}

  SparseLin lin(const StepExpr& e) const {
    SparseLin out;
    out.constant = e.constant;
    for (const auto& t : e.terms) out.terms.emplace_back(index(t.step, t.var), t.coef);
    return out;
  }
  int index(int k, StepVar v) const { return m_.x(k) + static_cast<int>(v); }

  // Largest value of lin over the variable box.
  double maxOver(const SparseLin& l) const {
    double v = l.constant;
    for (const auto& [i, a] : l.terms)
      v += std::max(a * m_.lower[static_cast<std::size_t>(i)], a * m_.upper[static_cast<std::size_t>(i)]);
    return v;
  }

  // lin <= 0 whenever relax == 0, where relax = constant + sum(coef * binary) is 0 or 1:
  // lin <= M relax with M = max(lin over the box).
  void addRelaxed(const SparseLin& l, const SparseLin& relax) {
    const double M = std::max(0.0, maxOver(l));
    SparseLin row = l;
    for (const auto& [i, a] : relax.terms) row.terms.emplace_back(i, -M * a);
    m_.addRow(std::move(row), -kBoundInfinity, M * relax.constant);
  }
  void addRelaxed(const StepRow& r, const SparseLin& relax) {
    SparseLin l = lin(r.expr);
    addRelaxed(l, relax);
    if (r.equality) {
      for (auto& [i, a] : l.terms) a = -a;
      l.constant = -l.constant;
      addRelaxed(l, relax);
    }
  }
  void addRelaxed(const std::vector<StepRow>& rows, const SparseLin& relax) {
    for (const auto& r : rows) addRelaxed(r, relax);
  }

 private:
  MinlpModel& m_;
};

}  // namespace

MinlpModel buildMinlp(const Formulation& f) {
  MinlpModel m;
  m.M = f.max_steps;
  m.R = static_cast<int>(f.regions.size());
  m.K = f.segments();
  // Variable box: every untrimmed step lies in a region and a trimmed one repeats an earlier
  // step or the stance foot, so the regions' and the stance foot's extents bound every step.
  Eigen::Vector2d lo = f.stance.position.head<2>(), hi = lo;
  double zlo = f.stance.position.z(), zhi = zlo;
  double ylo = std::min(f.breaks.front(), f.stance_yaw), yhi = std::max(f.breaks.back(), f.stance_yaw);
  for (const auto& r : f.regions) {
    lo = lo.cwiseMin(r.box_min);
    hi = hi.cwiseMax(r.box_max);
    zlo = std::min(zlo, r.z_min);
    zhi = std::max(zhi, r.z_max);
    ylo = std::min(ylo, r.yaw_min);
    yhi = std::max(yhi, r.yaw_max);
  }
  const double pad = 1e-6;
  for (int k = 1; k <= m.M; ++k) {
    m.addVariable(lo.x() - pad, hi.x() + pad, false);
    m.addVariable(lo.y() - pad, hi.y() + pad, false);
    m.addVariable(zlo - pad, zhi + pad, false);
    m.addVariable(ylo - pad, yhi + pad, false);
    m.addVariable(-1, 1, false);  // chords lie inside the unit circle
    m.addVariable(-1, 1, false);
    for (int a = 0; a < 4; ++a) m.addVariable(0, 0, false);  // bounds set below, from the box
  }
  for (int k = 1; k <= m.M; ++k)
    for (int r = 0; r < m.R; ++r) m.addVariable(0, 1, true);
  for (int k = 1; k <= m.M; ++k)
    for (int q = 0; q < m.K; ++q) m.addVariable(0, k < m.M ? 1 : 0, true);
  for (int k = 1; k <= m.M; ++k) m.addVariable(0, k <= f.min_steps ? 0 : 1, true);  // at least min_steps steps

  Builder B(m);
  for (int k = 1; k <= m.M; ++k) {
    const SparseLin trimmed = var(m.trim(k));
    // Step rows (reachability, yaw and height change), relaxed for trimmed steps.
    B.addRelaxed(stepRows(f, k), trimmed);
    // Displacement cost through e_k = displacement (free, hence 0, when trimmed).
    const std::vector<CostSquare> cost = stepCost(f, k);
    for (int a = 0; a < 4; ++a) {
      const SparseLin d = B.lin(cost[static_cast<std::size_t>(a)].expr);
      const double dmax = B.maxOver(d);
      SparseLin nd = d;
      for (auto& [i, c] : nd.terms) c = -c;
      nd.constant = -nd.constant;
      const double dmin = -B.maxOver(nd);
      const int e = m.e(k, a);
      m.lower[static_cast<std::size_t>(e)] = std::min(dmin, 0.0);
      m.upper[static_cast<std::size_t>(e)] = std::max(dmax, 0.0);
      SparseLin diff = var(e);
      diff.terms.insert(diff.terms.end(), nd.terms.begin(), nd.terms.end());
      diff.constant = nd.constant;
      B.addRelaxed(diff, trimmed);
      SparseLin ndiff = diff;
      for (auto& [i, c] : ndiff.terms) c = -c;
      ndiff.constant = -ndiff.constant;
      B.addRelaxed(ndiff, trimmed);
      m.squares.emplace_back(cost[static_cast<std::size_t>(a)].weight, var(e));
    }
    // Exactly one region unless trimmed; the region's rows hold where its binary is 1.
    SparseLin one;
    for (int r = 0; r < m.R; ++r) one.terms.emplace_back(m.region(k, r), 1);
    one.terms.emplace_back(m.trim(k), 1);
    m.addRow(one, 1, 1);
    for (int r = 0; r < m.R; ++r) B.addRelaxed(regionRows(f, k, r), SparseLin{{{m.region(k, r), -1.0}}, 1.0});
    // Rotation segment of step k (used by step k + 1; free when k + 1 is trimmed).
    if (k < m.M) {
      const int tn = m.trim(k + 1);
      SparseLin one_seg;
      for (int q = 0; q < m.K; ++q) one_seg.terms.emplace_back(m.segment(k, q), 1);
      m.addRow(one_seg, 1, 1);
      for (int q = 0; q < m.K; ++q)
        B.addRelaxed(segmentRows(f, k, q), SparseLin{{{m.segment(k, q), -1.0}, {tn, 1.0}}, 1.0});
      for (const auto& sq : rotationRegularisation(f, k)) m.squares.emplace_back(sq.weight, B.lin(sq.expr));
      // Trimming is monotone: once trimmed, every later step is.
      m.addRow(SparseLin{{{m.trim(k), 1}, {m.trim(k + 1), -1}}, 0}, -kBoundInfinity, 0);
    }
    // A trimmed step repeats the same foot's previous pose: p_k = p_{k-2} when t_k = 1.
    if (k >= 2) {
      for (StepVar v : {StepVar::X, StepVar::Y, StepVar::Z, StepVar::Yaw}) {
        StepExpr d;
        d.add(k, v, 1.0);
        if (k >= 3) {
          d.add(k - 2, v, -1.0);
        } else {
          const double stance[4] = {f.stance.position.x(), f.stance.position.y(), f.stance.position.z(), f.stance_yaw};
          d.constant = -stance[static_cast<int>(v)];
        }
        B.addRelaxed(StepRow{d, true}, SparseLin{{{m.trim(k), -1.0}}, 1.0});
      }
    }
    m.linear.emplace_back(m.trim(k), -f.trim_cost);
  }
  m.constant += f.trim_cost * m.M;
  // Terminal cost on the last two steps (copies of the last real step of each side).
  for (int k = m.M - 1; k <= m.M; ++k) {
    if (k >= 1)
      for (const auto& sq : goalCost(f, k, f.sideOf(k))) m.squares.emplace_back(sq.weight, B.lin(sq.expr));
    else
      m.constant += stanceGoalCost(f);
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
