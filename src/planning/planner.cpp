#include "footfall/planning/planner.hpp"

#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "backends.hpp"
#include "footfall/core/angles.hpp"
#include "footfall/core/error.hpp"
#include "formulation.hpp"
#include "native.hpp"

namespace footfall::planning {

const char* toString(PlanStatus s) {
  switch (s) {
    case PlanStatus::Optimal: return "optimal";
    case PlanStatus::Feasible: return "feasible";
    case PlanStatus::Infeasible: return "infeasible";
    case PlanStatus::Timeout: return "timeout";
  }
  return "unknown";
}

void FootstepProblem::validate() const {
  auto checkFoot = [](const Footstep& s, Side side, const char* name) {
    if (s.side != side) fail(ErrorCategory::Input, "{} has side {}", name, toString(s.side));
    if (!s.position.allFinite() || !std::isfinite(s.yaw_rad))
      fail(ErrorCategory::Input, "{} pose is not finite ({}, {}, {}, yaw {})", name, s.position.x(), s.position.y(),
           s.position.z(), s.yaw_rad);
  };
  checkFoot(start_left, Side::Left, "start left foot");
  checkFoot(start_right, Side::Right, "start right foot");
  if (!goal_xy_yaw.allFinite())
    fail(ErrorCategory::Input, "goal is not finite ({}, {}, yaw {})", goal_xy_yaw.x(), goal_xy_yaw.y(), goal_xy_yaw.z());
  if (max_steps < 1 || max_steps > 30) fail(ErrorCategory::Input, "max_steps must be in [1, 30], got {}", max_steps);
  if (min_steps < 1 || min_steps > max_steps)
    fail(ErrorCategory::Input, "min_steps must be in [1, max_steps = {}], got {}", max_steps, min_steps);
  if (regions.regions.empty()) fail(ErrorCategory::Input, "the region set is empty: nothing to step on");
  regions.validate();
}

namespace {

// Region assignment of the previous plan after dropping the steps already taken (those that
// coincide with the current feet), when its sides still match the problem's.
std::optional<detail::WarmStart> shiftWarmStart(const detail::Formulation& f, const FootstepProblem& problem,
                                                const FootstepPlan& previous) {
  std::size_t first = 0;
  for (std::size_t i = 0; i < previous.steps.size(); ++i) {
    const Footstep& s = previous.steps[i];
    const Footstep& cur = s.side == Side::Left ? problem.start_left : problem.start_right;
    if ((s.position - cur.position).norm() < 0.02) first = i + 1;
  }
  detail::WarmStart w;
  for (std::size_t i = first; i < previous.steps.size() && static_cast<int>(w.regions.size()) < f.max_steps; ++i) {
    const Footstep& s = previous.steps[i];
    if (s.side != f.sideOf(static_cast<int>(w.regions.size()) + 1)) return std::nullopt;
    int idx = -1;
    for (const auto& r : f.regions)
      if (r.id == s.region_id) idx = r.index;
    if (idx < 0) break;
    w.regions.push_back(idx);
  }
  if (w.regions.empty()) return std::nullopt;
  return w;
}

}  // namespace

PlanResult planFootsteps(const FootstepProblem& problem, const PlanOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const detail::Formulation f = detail::buildFormulation(problem, options);
  const auto deadline = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                 std::chrono::duration<double>(options.config.time_limit_s));
  PlanResult result;
  result.warnings = f.warnings;
  const std::string& solver = options.config.solver;
  detail::SearchOutcome out;
  if (solver == "native") {
    std::optional<detail::WarmStart> warm;
    if (options.warm_start) warm = shiftWarmStart(f, problem, *options.warm_start);
    out = detail::solveNative(f, options.config, deadline, warm ? &*warm : nullptr);
  } else if (solver == "bonmin") {
    out = detail::solveBonmin(f, options.config, deadline);
  } else if (solver == "cbc") {
    out = detail::solveCbc(f, options.config, deadline);
  } else if (solver == "astar") {
    out = detail::solveAstar(f, options.config, deadline);
  } else {
    fail(ErrorCategory::Config, "unknown planning.solver '{}'", solver);
  }
  result.solver = solver;
  // A MIQP that found nothing in time falls back to the lattice planner (the paper keeps walking
  // on the old plan; a coarse new one is better than none).
  if (out.status == PlanStatus::Timeout && solver != "astar" && options.config.astar_fallback) {
    const auto fallback_deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
    detail::SearchOutcome a = detail::solveAstar(f, options.config, fallback_deadline);
    if (a.status == PlanStatus::Feasible) {
      a.reason = fmt::format("{} timed out ({}); lattice A* fallback", solver, out.reason);
      a.nodes += out.nodes;
      out = a;
      result.solver = solver + "+astar";
    }
  }
  result.status = out.status;
  result.reason = out.reason;
  result.nodes = out.nodes;
  result.plan.steps = out.steps;
  if (result.hasPlan()) {
    // Every backend's plan is re-scored with the exact model objective.
    std::string why;
    const auto cost = detail::modelCost(f, out.steps, 1e-5, &why);
    if (!cost) fail(ErrorCategory::Internal, "{} returned a plan that violates the model: {}", solver, why);
    result.objective = *cost;
    result.lower_bound = std::min(out.lower_bound, *cost);
    result.gap = std::isfinite(result.lower_bound) ? (*cost - result.lower_bound) / std::max(1.0, std::abs(*cost)) : 1.0;
    // A backend that certified a surrogate (CBC's linearised cost) is optimal only if the exact
    // cost of its plan is within the gap of the bound.
    if (result.status == PlanStatus::Optimal && result.gap > options.config.mip_gap + 1e-9) result.status = PlanStatus::Feasible;
  } else {
    result.lower_bound = out.lower_bound;
  }
  result.plan.cost = result.objective;
  result.plan.optimal = result.status == PlanStatus::Optimal;
  result.solve_time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  result.plan.solve_time_ms = result.solve_time_ms;
  return result;
}

std::optional<double> evaluatePlanCost(const FootstepProblem& problem, const PlanOptions& options,
                                       const std::vector<Footstep>& steps) {
  const detail::Formulation f = detail::buildFormulation(problem, options);
  return detail::modelCost(f, steps, 1e-5);
}

}  // namespace footfall::planning
