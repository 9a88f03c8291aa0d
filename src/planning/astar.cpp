// Lattice planner (docs/planner.md, "Lattice A*"): footsteps from a fixed set of offsets in the
// stance foot's frame, each kept only if it lies in a region and satisfies the same model
// constraints as the MIQP, searched best-first on (cost so far + goal cost of the current feet).
// Any node is a complete plan; the cheapest one seen is returned. No optimality claim.

#include <algorithm>
#include <cmath>
#include <memory>
#include <queue>

#include "backends.hpp"

namespace footfall::planning::detail {

namespace {

struct Pose {
  double x = 0, y = 0, z = 0, yaw = 0;
  int region = -1;
};

struct LatticeNode {
  std::vector<Pose> steps;  ///< planned so far
  double cost = 0;          ///< displacement + trim costs
  double priority = 0;
};

// The model's constraints on step k (pose `cur`) after `prev` (rotation from the chord
// approximation unless prev is the stance foot); returns the step's cost or a negative value.
double stepCost(const Formulation& f, int k, const Pose& prev, const Pose& cur) {
  const Eigen::Vector2d cs = k == 1 ? Eigen::Vector2d(std::cos(prev.yaw), std::sin(prev.yaw)) : f.chordCosSin(prev.yaw);
  if (k > 1 && (prev.yaw < f.breaks.front() || prev.yaw > f.breaks.back())) return -1;
  const double eps = k == 1 ? 0.0 : f.rotation_error;
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector2d a = f.circleCentre(k, i);
    const Eigen::Vector2d centre(prev.x + cs.x() * a.x() - cs.y() * a.y(), prev.y + cs.y() * a.x() + cs.x() * a.y());
    const double rho = (f.circles[static_cast<std::size_t>(i)].radius - eps * a.norm()) * f.facet_factor;
    for (const auto& u : f.directions)
      if (u.x() * (cur.x - centre.x()) + u.y() * (cur.y - centre.y()) > rho) return -1;
  }
  const auto [wlo, whi] = f.yawWindow(k);
  if (cur.yaw - prev.yaw < wlo || cur.yaw - prev.yaw > whi) return -1;
  if (cur.z - prev.z > f.step_up || prev.z - cur.z > f.step_down) return -1;
  const double oy = f.lateralSign(k) * f.width_nominal;
  const double ex = cur.x - prev.x + cs.y() * oy, ey = cur.y - prev.y - cs.x() * oy;
  double c = f.step_w(0) * ex * ex + f.step_w(1) * ey * ey + f.step_w(2) * (cur.z - prev.z) * (cur.z - prev.z) +
             f.step_w(3) * (cur.yaw - prev.yaw) * (cur.yaw - prev.yaw) + f.trim_cost;
  if (k > 1) c += f.reg_w * cs.squaredNorm();
  return c;
}

double goalCost(const Formulation& f, const Pose& foot, Side side) {
  const Eigen::Vector2d t = f.goalTarget(side);
  const double dx = foot.x - t.x(), dy = foot.y - t.y(), dyaw = foot.yaw - f.goal.z();
  return f.goal_w * (dx * dx + dy * dy + f.goal_yaw_w * dyaw * dyaw);
}

}  // namespace

SearchOutcome solveAstar(const Formulation& f, const PlanningConfig& cfg, std::chrono::steady_clock::time_point deadline) {
  SearchOutcome out;
  const Pose stance{f.stance.position.x(), f.stance.position.y(), f.stance.position.z(), f.stance_yaw, -1};
  // Offsets in the stance frame, inside the reachability lens by construction of the ranges.
  const double xc = f.circles[0].centre.x();
  const double half = std::sqrt(std::max(0.0, f.circles[0].radius * f.circles[0].radius -
                                               std::pow(f.circles[0].centre.y() - f.width_nominal, 2)));
  std::vector<Eigen::Vector3d> offsets;  // forward, lateral, yaw change (outward positive)
  const auto& a = cfg.astar;
  for (int i = 0; i < a.forward_samples; ++i)
    for (int j = 0; j < a.lateral_samples; ++j)
      for (int q = 0; q < a.yaw_samples; ++q) {
        const double fx = xc - 0.9 * half + 1.8 * half * i / (a.forward_samples - 1);
        const double w = a.lateral_samples == 1 ? f.width_nominal
                                                : f.width_nominal + 0.06 * (2.0 * j / (a.lateral_samples - 1) - 1.0);
        const double dyaw = a.yaw_samples == 1 ? 0.0 : -f.yaw_in + (f.yaw_out + f.yaw_in) * q / (a.yaw_samples - 1);
        offsets.emplace_back(fx, w, dyaw);
      }
  auto cmp = [](const std::shared_ptr<LatticeNode>& l, const std::shared_ptr<LatticeNode>& r) { return l->priority > r->priority; };
  std::priority_queue<std::shared_ptr<LatticeNode>, std::vector<std::shared_ptr<LatticeNode>>, decltype(cmp)> open(cmp);
  open.push(std::make_shared<LatticeNode>());
  double best = std::numeric_limits<double>::infinity();
  std::vector<Pose> best_steps;
  long expansions = 0;
  while (!open.empty() && expansions < a.max_expansions && std::chrono::steady_clock::now() < deadline) {
    auto node = open.top();
    open.pop();
    ++expansions;
    const int k = static_cast<int>(node->steps.size()) + 1;
    if (k > f.max_steps) continue;
    const Pose& prev = node->steps.empty() ? stance : node->steps.back();
    const Pose& other = node->steps.size() >= 2 ? node->steps[node->steps.size() - 2] : stance;
    const double sgn = f.lateralSign(k);
    for (const auto& o : offsets) {
      Pose cur;
      const double c = std::cos(prev.yaw), s = std::sin(prev.yaw);
      cur.x = prev.x + c * o.x() - s * sgn * o.y();
      cur.y = prev.y + s * o.x() + c * sgn * o.y();
      cur.yaw = prev.yaw + sgn * o.z();
      for (const auto& r : f.regions) {
        if (((r.A * Eigen::Vector3d(cur.x, cur.y, cur.yaw) - r.b).array() > 0).any()) continue;
        Pose p = cur;
        p.z = r.plane_a * p.x + r.plane_b * p.y + r.plane_c;
        p.region = r.index;
        const double sc = stepCost(f, k, prev, p);
        if (sc < 0) continue;
        auto child = std::make_shared<LatticeNode>(*node);
        child->steps.push_back(p);
        child->cost += sc;
        // The last two feet: this step and the previous one (the stance foot for k = 1).
        const Pose& last_other = k == 1 ? stance : prev;
        (void)other;
        const double total = child->cost + goalCost(f, p, f.sideOf(k)) + goalCost(f, last_other, opposite(f.sideOf(k)));
        if (total < best && k >= f.min_steps) {
          best = total;
          best_steps = child->steps;
        }
        child->priority = total;
        open.push(std::move(child));
        break;
      }
    }
  }
  out.nodes = expansions;
  if (best_steps.empty()) {
    out.status = std::chrono::steady_clock::now() >= deadline ? PlanStatus::Timeout : PlanStatus::Infeasible;
    out.reason = "the lattice planner found no step into any region";
    return out;
  }
  for (std::size_t i = 0; i < best_steps.size(); ++i) {
    const Pose& p = best_steps[i];
    const RegionInfo& R = f.regions[static_cast<std::size_t>(p.region)];
    Footstep s;
    s.side = f.sideOf(static_cast<int>(i) + 1);
    s.position = Eigen::Vector3d(p.x, p.y, p.z);
    s.yaw_rad = p.yaw;
    s.normal = Eigen::Vector3d(-R.plane_a, -R.plane_b, 1.0).normalized();
    s.region_id = R.id;
    out.steps.push_back(s);
  }
  out.objective = best;
  out.lower_bound = -std::numeric_limits<double>::infinity();
  out.status = PlanStatus::Feasible;
  out.reason = "lattice plan (no optimality certificate)";
  return out;
}

}  // namespace footfall::planning::detail
