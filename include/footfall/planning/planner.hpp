#pragma once
// Footstep planning over safe convex regions: the mixed-integer convex formulation of Deits and
// Tedrake ("Footstep planning on uneven terrain with mixed-integer convex optimization",
// Humanoids 2014), solved to certified optimality by a native branch-and-bound
// (docs/planner.md), with Bonmin/CBC oracle backends and a lattice A* fallback.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "footfall/core/footstep.hpp"
#include "footfall/core/heightmap.hpp"
#include "footfall/core/region.hpp"
#include "footfall/core/robot.hpp"
#include "footfall/planning/config.hpp"

namespace footfall::planning {

struct FootstepProblem {
  RegionSet regions;
  Footstep start_left;   ///< current left foot (side must be Left)
  Footstep start_right;  ///< current right foot (side must be Right)
  Eigen::Vector3d goal_xy_yaw = Eigen::Vector3d::Zero();  ///< x, y, yaw of the stance midpoint at the goal
  int max_steps = 8;     ///< footsteps to plan at most (the solver chooses min_steps..max_steps)
  /// Footsteps to plan at least. 2 keeps a step of look-ahead: a plan whose first step leaves the
  /// other foot nowhere to go is not chosen just because it gets closer to the goal.
  int min_steps = 1;
  /// The foot that moves first; unset: the foot on the goal's side of the current stance.
  std::optional<Side> first_side;

  /// Throws Error(Input) naming the problem (NaN coordinates, wrong sides, max_steps < 1, ...).
  void validate() const;
};

enum class PlanStatus {
  Optimal,     ///< certified within the relative gap
  Feasible,    ///< a valid plan, optimality gap reported
  Infeasible,  ///< no plan exists in the model; `reason` says why
  Timeout,     ///< the time limit passed before any plan was found
};

const char* toString(PlanStatus s);

struct PlanResult {
  FootstepPlan plan;          ///< steps in execution order; cost, optimal, solve_time_ms filled
  PlanStatus status = PlanStatus::Infeasible;
  std::string solver;         ///< backend that produced the plan
  double objective = 0.0;     ///< model objective of the plan (equals plan.cost)
  double lower_bound = 0.0;   ///< proven lower bound on the optimal objective
  double gap = 0.0;           ///< (objective - lower_bound) / max(1, |objective|)
  long nodes = 0;             ///< branch-and-bound nodes (QP relaxations) solved
  double solve_time_ms = 0.0;
  std::string reason;         ///< for infeasible/timeout; empty otherwise
  std::vector<std::string> warnings;  ///< e.g. a current foot outside every region

  bool hasPlan() const { return status == PlanStatus::Optimal || status == PlanStatus::Feasible; }
};

struct PlanOptions {
  RobotConfig robot;
  PlanningConfig config;
  /// Previous plan (execution order, from the current stance); shifted by the steps taken since,
  /// it seeds the search with an incumbent when config.search.warm_start is on.
  const FootstepPlan* warm_start = nullptr;
};

PlanResult planFootsteps(const FootstepProblem& problem, const PlanOptions& options);

/// The model objective of a given plan (the cost the solvers minimise); nullopt when the plan does
/// not satisfy the model's constraints. Used to compare backends and to check plans.
std::optional<double> evaluatePlanCost(const FootstepProblem& problem, const PlanOptions& options,
                                       const std::vector<Footstep>& steps);

// --- validation ---------------------------------------------------------------------------------

struct PlanValidation {
  bool valid = true;
  std::vector<std::string> reasons;  ///< one line per violated rule, naming the step
};

/// Checks a plan against the robot and terrain (the "IsValidPlan" of the paper's Algorithm 1):
/// every step inside its region for its yaw and on its plane, reachable from the previous foot
/// (step limits in the stance foot's frame), yaw and height changes within limits, sides
/// alternating, and, with a heightmap, the swing path clear of the terrain.
PlanValidation validatePlan(const FootstepProblem& problem, const std::vector<Footstep>& steps,
                            const RobotConfig& robot, const Heightmap* heightmap = nullptr,
                            double tolerance = 1e-5);  // metres for positions, radians for yaw

}  // namespace footfall::planning
