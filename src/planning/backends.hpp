#pragma once
// Oracle and fallback backends over the same formulation (docs/planner.md, "Backends").

#include <chrono>

#include "native.hpp"

namespace footfall::planning::detail {

/// The same MIQP (with trim binaries and big-M region/segment constraints) solved by Bonmin's
/// hybrid outer-approximation branch-and-bound (B-Hyb: Ipopt NLPs + CBC).
SearchOutcome solveBonmin(const Formulation& f, const PlanningConfig& cfg, std::chrono::steady_clock::time_point deadline);

/// The MIQP with its quadratic cost replaced by a piecewise-linear outer approximation, solved by
/// CBC as a MILP (an approximate oracle: its plan is re-scored with the exact objective).
SearchOutcome solveCbc(const Formulation& f, const PlanningConfig& cfg, std::chrono::steady_clock::time_point deadline);

/// Lattice A* over discrete step offsets, each step snapped into a region.
SearchOutcome solveAstar(const Formulation& f, const PlanningConfig& cfg, std::chrono::steady_clock::time_point deadline);

}  // namespace footfall::planning::detail
