#pragma once
// Side-by-side planner benchmark (footfall bench planner): the same random block fields solved
// by each backend, plus a replanning sequence with warm starts (docs/results/planner.md).

#include <cstdint>
#include <string>
#include <vector>

#include "footfall/core/json.hpp"
#include "footfall/planning/planner.hpp"

namespace footfall::planning {

struct PlannerBenchmarkOptions {
  int problems = 50;
  std::uint64_t seed = 1;
  int footsteps_total = 8;         ///< N = planned steps + the two current feet
  int footsteps_total_max = 0;     ///< > footsteps_total: N varies over footsteps_total..this by seed
  int min_regions = 3, max_regions = 20;
  std::vector<std::string> solvers = {"native", "bonmin", "cbc", "astar"};
  double time_limit_s = 10.0;      ///< per problem and solver
  int walk_replans = 20;           ///< replanning sequence length (0: skip)
};

/// Runs the benchmark; per solver: p50_ms, p95_ms, max_ms, solved, optimal,
/// max_rel_objective_diff_vs_bonmin (when Bonmin is among the solvers), mean objective ratio
/// vs native; plus "warm_replan" with p50_ms/p95_ms of native replans with and without warm start.
Json runPlannerBenchmark(const PlannerBenchmarkOptions& options, const RobotConfig& robot, const PlanningConfig& config);

}  // namespace footfall::planning
