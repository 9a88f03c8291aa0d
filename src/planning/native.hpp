#pragma once
// Native branch-and-bound over the dense QP solver (docs/planner.md, "Native branch-and-bound").

#include <chrono>
#include <vector>

#include "formulation.hpp"

namespace footfall::planning::detail {

struct SearchOutcome {
  PlanStatus status = PlanStatus::Infeasible;
  std::vector<Footstep> steps;
  double objective = 0;
  double lower_bound = 0;
  long nodes = 0;
  std::string reason;
};

/// An assignment of regions (indices into Formulation::regions) to steps 1..n, tried as the first
/// incumbent (the previous plan shifted by the steps already taken).
struct WarmStart {
  std::vector<int> regions;
};

SearchOutcome solveNative(const Formulation& f, const PlanningConfig& cfg, std::chrono::steady_clock::time_point deadline,
                          const WarmStart* warm);

}  // namespace footfall::planning::detail
