#pragma once

#include <string>
#include <vector>

#include "footfall/core/config.hpp"

namespace footfall::planning {

/// Cost weights of the footstep objective (docs/planner.md, "Cost").
struct PlanningCostConfig {
  /// Per-axis weights [x, y, z, yaw] of a step's displacement from the nominal stance (world
  /// axes; x and y should be equal so the cost does not depend on the walking direction).
  std::vector<double> step_axis_weights = {1.0, 1.0, 1.0, 0.5};
  double goal_yaw_weight = 0.5;       ///< yaw error weight relative to position in the goal cost
  double rotation_regularisation = 1e-4;  ///< weight on cos^2 + sin^2 auxiliaries (makes the QP strictly convex)

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

/// Reachability geometry and approximations (docs/planner.md, "Reachability", "Rotation").
struct PlanningModelConfig {
  /// Sides of the polygon inscribed in each reachability circle: it gives up r (1 - cos(pi / n))
  /// of reach (8: 3.9 cm of the 0.51 m circle, which left the robot stuck 2 cm short of a
  /// 0.35 m stride between cinder-block rows; 16: 1 cm).
  int polygon_sides = 16;
  double yaw_padding_rad = 0.6;        ///< rotation domain: start/goal yaw span widened by this
  double region_tolerance_m = 1e-6;    ///< validation slack for region and reachability rows

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

/// Branch-and-bound search (docs/planner.md, "Native branch-and-bound").
struct PlanningSearchConfig {
  int max_nodes = 200000;              ///< node limit; the best plan found so far is returned
  bool dive = true;                    ///< round relaxed solutions into incumbents
  bool warm_start = true;              ///< use the previous plan (shifted) as first incumbent

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

/// Lattice A* fallback (docs/planner.md, "Lattice A*").
struct PlanningAstarConfig {
  int forward_samples = 5;             ///< forward offsets between -backward_max and forward_max
  int lateral_samples = 3;             ///< widths between width_min and width_max
  int yaw_samples = 3;                 ///< yaw changes between the inward and outward limits
  int max_expansions = 20000;

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

/// Mixed-integer footstep planning (Deits & Tedrake 2014). Robot limits come from RobotConfig.
struct PlanningConfig {
  std::string solver = "native";       ///< native branch-and-bound; oracles: bonmin, cbc; astar lattice
  int rotation_segments = 5;           ///< piecewise-linear pieces of sin/cos over the yaw range
  double goal_weight = 100.0;          ///< terminal cost on the last two steps
  double step_weight = 1.0;            ///< quadratic displacement from the nominal stance
  double trim_cost = 1.0;              ///< per-step cost so fewer steps are preferred
  double time_limit_s = 0.5;           ///< return the best certified-feasible plan after this
  double mip_gap = 1e-4;               ///< relative optimality gap at which branch-and-bound stops
  /// Bonmin algorithm of the bonmin oracle. B-OA (outer-approximation decomposition) is exact
  /// for convex MINLPs and the fastest here; the branch-and-cut variants are kept for comparison.
  std::string bonmin_algorithm = "B-OA";
  bool astar_fallback = true;          ///< run the lattice A* when the MIQP finds no plan in time
  PlanningCostConfig cost;
  PlanningModelConfig model;
  PlanningSearchConfig search;
  PlanningAstarConfig astar;

  void visitFields(ConfigVisitor& v);
  void validate() const;
};

}  // namespace footfall::planning
