#include "native.hpp"

#include <algorithm>
#include <iterator>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <queue>
#include <set>

#include <fmt/format.h>

#include "footfall/planning/qp.hpp"

namespace footfall::planning::detail {

namespace {

// Rows of one shared row set in the layout of a subproblem, by their nonzeros.
struct RowBlock {
  QpRowSet eq, in;
};

RowBlock toBlock(const RowSet& rs) {
  RowBlock b;
  for (std::size_t i = 0; i < rs.eq_rows.size(); ++i) b.eq.add(rs.eq_rows[i].transpose(), rs.eq_rhs[i]);
  for (std::size_t i = 0; i < rs.in_rows.size(); ++i) b.in.add(rs.in_rows[i].transpose(), rs.in_rhs[i]);
  return b;
}

RowBlock toBlock(const Layout& L, const std::vector<StepRow>& rows) {
  RowSet rs;
  rs.cols = L.size();
  rs.add(L, rows);
  return toBlock(rs);
}

// Everything about the n-step subproblem that is shared by its nodes.
struct Subproblem {
  int n = 0;
  Layout L;
  Objective objective;
  QpFactor factor;
  RowBlock static_rows;
  std::vector<std::vector<int>> allowed;  ///< per step (0-based)
  /// Region, region-hull and segment rows built once per key {kind, k, ...} and reused by nodes.
  std::map<std::vector<int>, RowBlock> blocks;

  const RowBlock& block(const Formulation& f, std::vector<int> key) {
    auto it = blocks.find(key);
    if (it != blocks.end()) return it->second;
    const int k = key[1];
    std::vector<StepRow> rows;
    if (key[0] == 0) {
      rows = regionRows(f, k, key[2]);
    } else if (key[0] == 1) {
      rows = regionHullRows(f, k, std::vector<int>(key.begin() + 2, key.end()));
    } else {
      rows = segmentHullRows(f, k, key[2], key[3]);
    }
    return blocks.emplace(std::move(key), toBlock(L, rows)).first->second;
  }
};

/// Active inequalities of a solved relaxation, by row block (nullptr: the static rows) and row.
using ActiveRows = std::vector<std::pair<const RowBlock*, int>>;

struct Node {
  std::shared_ptr<const ActiveRows> hint;  ///< the parent's active rows (QP warm start)
  double bound = -kInf;
  int n = 0;
  int depth = 0;
  double tiebreak = 0;  ///< smaller first among equal bounds (how far the relaxed point was)
  long order = 0;
  std::vector<int> region;              ///< per step; -1 = relaxed over the allowed set
  std::vector<std::pair<int, int>> seg;  ///< per step k < n: segment interval
};

struct NodeOrder {
  bool depth_first = true;  ///< until the first incumbent: deepest node first
  bool operator()(const std::shared_ptr<Node>& a, const std::shared_ptr<Node>& b) const {
    if (depth_first) {
      if (a->depth != b->depth) return a->depth < b->depth;
      if (a->tiebreak != b->tiebreak) return a->tiebreak > b->tiebreak;
      return a->bound > b->bound;
    }
    if (a->bound != b->bound) return a->bound > b->bound;
    if (a->depth != b->depth) return a->depth < b->depth;
    if (a->tiebreak != b->tiebreak) return a->tiebreak > b->tiebreak;
    return a->order > b->order;
  }
};

// Largest violation of region r's rows by (x, y, yaw); <= 0 inside.
double regionViolation(const RegionInfo& R, double x, double y, double yaw) {
  return (R.A * Eigen::Vector3d(x, y, yaw) - R.b).maxCoeff();
}

class Search {
 public:
  Search(const Formulation& f, const PlanningConfig& cfg, std::chrono::steady_clock::time_point deadline)
      : f_(f), cfg_(cfg), deadline_(deadline) {}

  SearchOutcome run(const WarmStart* warm) {
    SearchOutcome out;
    if (f_.regions.empty()) {
      out.status = PlanStatus::Infeasible;
      out.reason = "no usable regions";
      return out;
    }
    if (f_.allowedRegions(1).empty()) {
      out.status = PlanStatus::Infeasible;
      out.reason = fmt::format("no region is within one step of the {} stance foot at ({:.3f}, {:.3f}, {:.3f})",
                               toString(f_.stance.side), f_.stance.position.x(), f_.stance.position.y(), f_.stance.position.z());
      return out;
    }
    // Indexed by n - 1; plans shorter than min_steps are never searched, so their slots stay empty.
    subs_.resize(static_cast<std::size_t>(f_.max_steps));
    for (int n = f_.min_steps; n <= f_.max_steps; ++n) subs_[static_cast<std::size_t>(n - 1)] = makeSubproblem(n);
    if (warm && cfg_.search.warm_start) tryWarmStart(*warm);
    for (int n = f_.min_steps; n <= f_.max_steps; ++n) {
      auto root = std::make_shared<Node>();
      root->n = n;
      root->region.assign(static_cast<std::size_t>(n), -1);
      root->seg.assign(static_cast<std::size_t>(n > 1 ? n - 1 : 0), {0, f_.segments() - 1});
      // Yaw of step k lies within the accumulated yaw-change windows: drop segments outside.
      double ylo = f_.stance_yaw, yhi = f_.stance_yaw;
      bool empty = false;
      for (int k = 1; k < n; ++k) {
        const auto [wlo, whi] = f_.yawWindow(k);
        ylo += wlo;
        yhi += whi;
        int a = f_.segments(), b = -1;
        for (int q = 0; q < f_.segments(); ++q)
          if (f_.breaks[static_cast<std::size_t>(q + 1)] >= ylo - 1e-9 && f_.breaks[static_cast<std::size_t>(q)] <= yhi + 1e-9) {
            a = std::min(a, q);
            b = std::max(b, q);
          }
        if (a > b) empty = true;
        root->seg[static_cast<std::size_t>(k - 1)] = {a, b};
      }
      if (empty) continue;
      root->order = counter_++;
      queue_.push(root);
    }
    bool limit_hit = false;
    while (!queue_.empty()) {
      if (order_.depth_first && std::isfinite(best_)) {
        // First incumbent found: switch to best-first so the lower bound rises.
        std::vector<std::shared_ptr<Node>> open;
        while (!queue_.empty()) {
          open.push_back(queue_.top());
          queue_.pop();
        }
        order_.depth_first = false;
        queue_ = decltype(queue_)(order_);
        for (auto& n : open) queue_.push(std::move(n));
      }
      if (!order_.depth_first && queue_.top()->bound >= cutoff()) break;  // gap closed for every open node
      if (std::chrono::steady_clock::now() >= deadline_ || nodes_ >= cfg_.search.max_nodes) {
        limit_hit = true;
        break;
      }
      auto node = queue_.top();
      queue_.pop();
      // Plunge: follow the most promising child depth-first (finds incumbents early), leaving its
      // siblings in the best-first queue.
      while (node) {
        children_.clear();
        process(*node);
        node.reset();
        if (children_.empty()) break;
        std::size_t pick = 0;
        for (std::size_t i = 1; i < children_.size(); ++i)
          if (children_[i]->tiebreak < children_[pick]->tiebreak) pick = i;
        for (std::size_t i = 0; i < children_.size(); ++i)
          if (i == pick)
            node = children_[i];
          else
            queue_.push(children_[i]);
        if (std::chrono::steady_clock::now() >= deadline_ || nodes_ >= cfg_.search.max_nodes) {
          queue_.push(node);
          break;
        }
      }
    }
    double open_bound = lost_bound_;
    while (!queue_.empty()) {
      open_bound = std::min(open_bound, queue_.top()->bound);
      queue_.pop();
    }
    out.nodes = nodes_;
    if (std::isfinite(best_)) {
      out.steps = best_steps_;
      out.objective = best_;
      out.lower_bound = std::min(best_, open_bound);
      const double gap = (best_ - out.lower_bound) / std::max(1.0, std::abs(best_));
      out.status = gap <= cfg_.mip_gap + 1e-12 ? PlanStatus::Optimal : PlanStatus::Feasible;
      if (out.status == PlanStatus::Feasible)
        out.reason = limit_hit ? "time or node limit reached before optimality was certified" : "numerical difficulties in some relaxations";
      return out;
    }
    out.lower_bound = open_bound;
    if (limit_hit) {
      out.status = PlanStatus::Timeout;
      out.reason = fmt::format("no plan found within the limits ({} nodes)", nodes_);
    } else {
      out.status = PlanStatus::Infeasible;
      out.reason = "no sequence of regions admits a plan within the step limits (every branch is infeasible)";
    }
    return out;
  }

 private:
  Subproblem makeSubproblem(int n) {
    Subproblem s;
    s.n = n;
    s.L = Layout{n};
    s.objective = buildObjective(f_, n);
    s.factor = QpFactor(s.objective.H);
    s.static_rows = toBlock(buildStaticRows(f_, n));
    for (int k = 1; k <= n; ++k) s.allowed.push_back(f_.allowedRegions(k));
    return s;
  }

  // Regions each step may use at a node: fixed ones, else those reachable from the previous
  // step's set (forward from the stance foot) and able to reach the next step's set (backward
  // from the last step), so fixing any step narrows the steps on both sides of it.
  std::optional<std::vector<std::vector<int>>> nodeAllowed(const Subproblem& s, const std::vector<int>& region) const {
    std::vector<std::vector<int>> out(static_cast<std::size_t>(s.n));
    for (int k = 1; k <= s.n; ++k) {
      auto& cand = out[static_cast<std::size_t>(k - 1)];
      cand = k == 1 ? s.allowed[0] : f_.successorsOf(out[static_cast<std::size_t>(k - 2)], k);
      const int r = region[static_cast<std::size_t>(k - 1)];
      if (r >= 0) {
        if (!std::binary_search(cand.begin(), cand.end(), r)) return std::nullopt;
        cand = {r};
      }
      if (cand.empty()) return std::nullopt;
    }
    for (int k = s.n - 1; k >= 1; --k) {
      auto& cand = out[static_cast<std::size_t>(k - 1)];
      const auto pred = f_.predecessorsOf(out[static_cast<std::size_t>(k)], k + 1);
      std::vector<int> both;
      std::set_intersection(cand.begin(), cand.end(), pred.begin(), pred.end(), std::back_inserter(both));
      if (both.empty()) return std::nullopt;
      cand = std::move(both);
    }
    return out;
  }

  double tolerance() const { return cfg_.mip_gap * std::max(1.0, std::abs(best_)); }
  double cutoff() const { return std::isfinite(best_) ? best_ - tolerance() : kInf; }

  // Solves the relaxation of a node; nullopt if infeasible or not better than the incumbent.
  std::optional<std::pair<double, Eigen::VectorXd>> relax(const Subproblem& s, const std::vector<int>& region,
                                                          const std::vector<std::pair<int, int>>& seg, bool count = true) {
    const auto allowed = nodeAllowed(s, region);
    if (!allowed) return std::nullopt;
    Subproblem& sub = subs_[static_cast<std::size_t>(s.n - 1)];
    parts_.clear();
    for (int k = 1; k <= s.n; ++k) {
      const int r = region[static_cast<std::size_t>(k - 1)];
      if (r >= 0) {
        parts_.push_back(&sub.block(f_, {0, k, r}));
      } else {
        std::vector<int> key{1, k};
        const auto& a = (*allowed)[static_cast<std::size_t>(k - 1)];
        key.insert(key.end(), a.begin(), a.end());
        parts_.push_back(&sub.block(f_, std::move(key)));
      }
      if (k < s.n) {
        const auto [lo, hi] = seg[static_cast<std::size_t>(k - 1)];
        parts_.push_back(&sub.block(f_, {2, k, lo, hi}));
      }
    }
    eq_rows_.clear();
    in_rows_.clear();
    const RowBlock& st = sub.static_rows;
    for (int i = 0; i < st.eq.rows(); ++i) eq_rows_.push_back(st.eq.row(i));
    for (int i = 0; i < st.in.rows(); ++i) in_rows_.push_back(st.in.row(i));
    offsets_.clear();
    for (const RowBlock* b : parts_) {
      offsets_.push_back(static_cast<int>(in_rows_.size()));
      for (int i = 0; i < b->eq.rows(); ++i) eq_rows_.push_back(b->eq.row(i));
      for (int i = 0; i < b->in.rows(); ++i) in_rows_.push_back(b->in.row(i));
    }
    QpOptions opt;
    opt.cutoff = cutoff() - s.objective.constant;
    opt.feasibility_tol = 1e-9;
    // Warm start: the rows active at the parent, where this node still has them.
    hint_rows_.clear();
    if (hint_in_) {
      for (const auto& [blk, row] : *hint_in_) {
        if (blk == nullptr) {
          hint_rows_.push_back(row);
          continue;
        }
        for (std::size_t i = 0; i < parts_.size(); ++i)
          if (parts_[i] == blk) hint_rows_.push_back(offsets_[i] + row);
      }
      opt.hint = &hint_rows_;
    }
    if (count) ++nodes_;
    const QpResult qp = solveQp(s.factor, s.objective.g, eq_rows_, in_rows_, opt);
    if (qp.status == QpStatus::IterationLimit) {
      lost_bound_ = std::min(lost_bound_, current_bound_);
      return std::nullopt;
    }
    if (qp.status != QpStatus::Optimal) return std::nullopt;
    last_active_.clear();
    const int static_rows = sub.static_rows.in.rows();
    for (int row : qp.active_inequalities) {
      if (row < static_rows) {
        last_active_.emplace_back(nullptr, row);
        continue;
      }
      std::size_t i = parts_.size();
      while (i > 0 && offsets_[i - 1] > row) --i;
      if (i > 0) last_active_.emplace_back(parts_[i - 1], row - offsets_[i - 1]);
    }
    return std::pair{qp.objective + s.objective.constant, qp.x};
  }

  void updateIncumbent(const Subproblem& s, double value, const Eigen::VectorXd& v, const std::vector<int>& region) {
    if (value >= best_) return;
    best_ = value;
    best_steps_ = extractSteps(f_, s.n, v, region);
  }

  // Rounds a relaxed solution: nearest allowed region per relaxed step, segment of each yaw.
  void dive(const Subproblem& s, const std::vector<int>& region, const Eigen::VectorXd& v) {
    std::vector<int> rounded = region;
    const auto allowed = nodeAllowed(s, region);
    if (!allowed) return;
    for (int k = 1; k <= s.n; ++k) {
      int& r = rounded[static_cast<std::size_t>(k - 1)];
      if (r >= 0) continue;
      double best = kInf;
      for (int cand : (*allowed)[static_cast<std::size_t>(k - 1)]) {
        const double viol = regionViolation(f_.regions[static_cast<std::size_t>(cand)], v(s.L.x(k)), v(s.L.y(k)), v(s.L.yaw(k)));
        if (viol < best) {
          best = viol;
          r = cand;
        }
      }
    }
    std::vector<int> key = rounded;
    key.push_back(-1000 - s.n);
    if (!tried_.insert(key).second) return;
    solveFixed(s, rounded, &v);
  }

  // Fixes regions and (from the yaws of `v`, or a first solve) rotation segments; incumbent if feasible.
  void solveFixed(const Subproblem& s, const std::vector<int>& rounded, const Eigen::VectorXd* v) {
    std::vector<std::pair<int, int>> seg(static_cast<std::size_t>(s.n - 1), {0, f_.segments() - 1});
    Eigen::VectorXd sol;
    if (v) {
      sol = *v;
    } else {
      auto r = relax(s, rounded, seg);
      if (!r) return;
      sol = r->second;
    }
    for (int pass = 0; pass < 2; ++pass) {
      for (int k = 1; k < s.n; ++k) {
        const int q = f_.segmentOf(sol(s.L.yaw(k)));
        seg[static_cast<std::size_t>(k - 1)] = {q, q};
      }
      auto r = relax(s, rounded, seg);
      if (!r) return;
      if (consistent(s, r->second, seg) < 0) {
        updateIncumbent(s, r->first, r->second, rounded);
        return;
      }
      sol = r->second;
    }
  }

  bool offChord(const Subproblem& s, const Eigen::VectorXd& v, const std::vector<std::pair<int, int>>& seg, int k) const {
    const auto [lo, hi] = seg[static_cast<std::size_t>(k - 1)];
    if (lo == hi) return false;
    const Eigen::Vector2d cs = f_.chordCosSin(v(s.L.yaw(k)));
    return std::abs(cs.x() - v(s.L.c(k))) > 1e-7 || std::abs(cs.y() - v(s.L.s(k))) > 1e-7;
  }

  // First step k < n whose rotation auxiliaries are off the chord curve; -1 if none.
  int consistent(const Subproblem& s, const Eigen::VectorXd& v, const std::vector<std::pair<int, int>>& seg) const {
    for (int k = 1; k < s.n; ++k) {
      const auto [lo, hi] = seg[static_cast<std::size_t>(k - 1)];
      if (lo == hi) continue;
      const Eigen::Vector2d cs = f_.chordCosSin(v(s.L.yaw(k)));
      if (std::abs(cs.x() - v(s.L.c(k))) > 1e-7 || std::abs(cs.y() - v(s.L.s(k))) > 1e-7) return k;
    }
    return -1;
  }

  void tryWarmStart(const WarmStart& warm) {
    const int m = static_cast<int>(warm.regions.size());
    for (int n = std::max(f_.min_steps, m - 1); n <= std::min(m + 1, f_.max_steps); ++n) {
      std::vector<int> regions(static_cast<std::size_t>(n));
      bool ok = true;
      for (int k = 1; k <= n; ++k) {
        const int r = warm.regions[static_cast<std::size_t>(std::min(k, m) - 1)];
        if (r < 0) ok = false;
        regions[static_cast<std::size_t>(k - 1)] = r;
      }
      if (!ok) continue;
      // Steps past the old plan's end repeat the last same-side region when there is one.
      for (int k = m + 1; k <= n; ++k)
        if (k - 2 >= 1) regions[static_cast<std::size_t>(k - 1)] = regions[static_cast<std::size_t>(k - 3)];
      solveFixed(subs_[static_cast<std::size_t>(n - 1)], regions, nullptr);
    }
  }

  void push(const Node& parent, double bound, double tiebreak, std::vector<int> region, std::vector<std::pair<int, int>> seg) {
    auto c = std::make_shared<Node>();
    c->bound = bound;
    c->n = parent.n;
    c->depth = parent.depth + 1;
    c->tiebreak = tiebreak;
    c->order = counter_++;
    c->region = std::move(region);
    c->seg = std::move(seg);
    c->hint = child_hint_;
    children_.push_back(std::move(c));
  }

  void process(const Node& node) {
    const Subproblem& s = subs_[static_cast<std::size_t>(node.n - 1)];
    current_bound_ = node.bound;
    hint_in_ = node.hint.get();
    auto r = relax(s, node.region, node.seg);
    if (!r) return;
    child_hint_ = std::make_shared<const ActiveRows>(last_active_);
    const auto& [value, v] = *r;
    if (value >= cutoff()) return;
    // Branching. Rotations first, of the steps whose regions are fixed, from the stance foot
    // outward: a relaxed rotation shrinks the circle centres and inflates the next step's reach.
    // Then the region of the step whose relaxed position lies farthest outside every region it
    // may use (the goal cost pulls the last steps across gaps the hull relaxation ignores);
    // when every relaxed step lies inside one of its regions, the first unfixed step.
    int branch_step = -1;
    double worst = 1e-9;
    std::optional<std::vector<std::vector<int>>> allowed;
    for (int k = 1; k <= s.n; ++k) {
      if (node.region[static_cast<std::size_t>(k - 1)] >= 0) {
        if (k < s.n && offChord(s, v, node.seg, k)) {
          const auto [lo, hi] = node.seg[static_cast<std::size_t>(k - 1)];
          const int q = std::clamp(f_.segmentOf(v(s.L.yaw(k))), lo, hi);
          const std::pair<int, int> parts[3] = {{q, q}, {lo, q - 1}, {q + 1, hi}};
          for (int i = 0; i < 3; ++i) {
            if (parts[i].first > parts[i].second) continue;
            auto seg = node.seg;
            seg[static_cast<std::size_t>(k - 1)] = parts[i];
            push(node, value, i, node.region, std::move(seg));
          }
          return;
        }
        continue;
      }
      if (!allowed) allowed = nodeAllowed(s, node.region);
      if (!allowed) return;
      double nearest = kInf;
      for (int cand : (*allowed)[static_cast<std::size_t>(k - 1)])
        nearest = std::min(nearest, regionViolation(f_.regions[static_cast<std::size_t>(cand)], v(s.L.x(k)), v(s.L.y(k)), v(s.L.yaw(k))));
      if (nearest > worst) {
        worst = nearest;
        branch_step = k;
      }
    }
    if (branch_step < 0)
      for (int k = 1; k <= s.n && branch_step < 0; ++k)
        if (node.region[static_cast<std::size_t>(k - 1)] < 0) branch_step = k;
    if (branch_step > 0) {
      const int k = branch_step;
      if (cfg_.search.dive) dive(s, node.region, v);
      if (value >= cutoff()) return;
      for (int cand : (*allowed)[static_cast<std::size_t>(k - 1)]) {
        auto region = node.region;
        region[static_cast<std::size_t>(k - 1)] = cand;
        const double viol = regionViolation(f_.regions[static_cast<std::size_t>(cand)], v(s.L.x(k)), v(s.L.y(k)), v(s.L.yaw(k)));
        push(node, value, std::max(0.0, viol), std::move(region), node.seg);
      }
      return;
    }
    updateIncumbent(s, value, v, node.region);
  }

  const Formulation& f_;
  const PlanningConfig& cfg_;
  std::chrono::steady_clock::time_point deadline_;
  std::vector<Subproblem> subs_;
  std::vector<const RowBlock*> parts_;
  std::vector<int> offsets_;    // first inequality row of each part in the node's matrices
  std::vector<int> hint_rows_;  // the warm-start rows as row indices of the node's matrices
  const ActiveRows* hint_in_ = nullptr;
  ActiveRows last_active_;
  std::shared_ptr<const ActiveRows> child_hint_;
  std::vector<QpRow> eq_rows_, in_rows_;  // constraint rows of the node being solved
  NodeOrder order_;
  std::priority_queue<std::shared_ptr<Node>, std::vector<std::shared_ptr<Node>>, NodeOrder> queue_{order_};
  std::set<std::vector<int>> tried_;
  std::vector<std::shared_ptr<Node>> children_;
  double best_ = kInf;
  std::vector<Footstep> best_steps_;
  long nodes_ = 0;
  long counter_ = 0;
  double lost_bound_ = kInf;
  double current_bound_ = -kInf;
};

}  // namespace

SearchOutcome solveNative(const Formulation& f, const PlanningConfig& cfg, std::chrono::steady_clock::time_point deadline,
                          const WarmStart* warm) {
  Search search(f, cfg, deadline);
  return search.run(warm);
}

}  // namespace footfall::planning::detail
