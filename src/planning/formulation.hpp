#pragma once
// The footstep MIQP shared by every backend (docs/planner.md): problem geometry, reachability
// circles and their inscribed polygons, rotation segments, cost, and the constraint rows of the
// n-step subproblem for a given choice of regions and rotation segments.

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "footfall/planning/planner.hpp"

namespace footfall::planning::detail {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// One region with what the solvers precompute about it.
struct RegionInfo {
  int index = 0;  ///< position in the problem's RegionSet
  int id = 0;
  Eigen::Matrix<double, Eigen::Dynamic, 3> A;
  Eigen::VectorXd b;
  double plane_a = 0, plane_b = 0, plane_c = 0;  ///< z = a x + b y + c
  std::vector<Eigen::Vector2d> xy_vertices;      ///< projection of the (x, y, yaw) polytope's vertices
  double yaw_min = 0, yaw_max = 0;               ///< yaw range of the polytope
  double z_min = 0, z_max = 0;                   ///< plane height range over the polytope
  Eigen::Vector2d box_min, box_max;              ///< xy bounding box
  std::vector<Eigen::Vector2d> xy_hull;          ///< counter-clockwise convex hull of xy_vertices
  bool from_stance = false;                      ///< can host step 1 (reachable from the stance foot)
  /// Regions that can host the next step after this one, by the side of that step (0 left,
  /// 1 right), and regions that can host the previous step before this one, by this step's side.
  std::array<std::vector<int>, 2> successors, predecessors;
};

/// Rows of a small convex polygon {v : N v <= h} (2D) in some pair of coordinates.
struct Halfplanes {
  Eigen::Matrix<double, Eigen::Dynamic, 2> N;
  Eigen::VectorXd h;
};

struct Circle {
  Eigen::Vector2d centre;  ///< in the stance foot's frame, for a left swing foot (mirror y for right)
  double radius = 0;
};

struct Formulation {
  // --- problem ---
  Side first_side = Side::Left;
  Footstep stance;        ///< the foot that stays down for the first step (predecessor of step 1)
  double stance_yaw = 0;  ///< stance yaw; every other yaw is unwrapped onto its branch
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();  ///< x, y, unwrapped yaw
  int max_steps = 1;
  int min_steps = 1;  ///< plans shorter than this are not allowed
  std::vector<RegionInfo> regions;
  std::vector<std::string> warnings;

  // --- robot limits ---
  double width_nominal = 0.26;
  double yaw_out = 0, yaw_in = 0, step_up = 0, step_down = 0;

  // --- reachability: two circles, each replaced by an inscribed polygon ---
  std::array<Circle, 2> circles;
  std::vector<Eigen::Vector2d> directions;  ///< facet normals of the inscribed polygons (world frame)
  double facet_factor = 1;                  ///< cos(pi / sides): inscribed polygon's apothem / radius
  double rotation_error = 0;                ///< max |(c, s) - (cos, sin)| of the chord approximation

  // --- rotation segments over [breaks.front(), breaks.back()] ---
  std::vector<double> breaks;
  std::vector<Eigen::Vector2d> cos_line, sin_line;  ///< per segment (slope, intercept) in yaw
  std::vector<Halfplanes> cos_hull, sin_hull;       ///< per interval lo*K+hi of segments

  // --- cost ---
  Eigen::Vector4d step_w = Eigen::Vector4d::Ones();  ///< step_weight * axis weights
  double goal_w = 100, goal_yaw_w = 0.5, reg_w = 1e-4, trim_cost = 1;

  int segments() const { return static_cast<int>(breaks.size()) - 1; }
  Side sideOf(int k) const { return (k % 2 == 1) ? first_side : opposite(first_side); }
  /// +1 for a left swing foot (its nominal place is to the left of the stance), -1 for right.
  double lateralSign(int k) const { return sideOf(k) == Side::Left ? 1.0 : -1.0; }
  /// Circle centre for step k's side, in the stance frame.
  Eigen::Vector2d circleCentre(int k, int i) const {
    const Eigen::Vector2d a = circles[static_cast<std::size_t>(i)].centre;
    return {a.x(), lateralSign(k) * a.y()};
  }
  /// Yaw change window (lo, hi) of step k relative to its predecessor.
  std::pair<double, double> yawWindow(int k) const {
    return sideOf(k) == Side::Left ? std::pair{-yaw_in, yaw_out} : std::pair{-yaw_out, yaw_in};
  }
  int segmentOf(double yaw) const;
  Eigen::Vector2d chordCosSin(double yaw) const;
  /// Goal xy target of a foot of `side`.
  Eigen::Vector2d goalTarget(Side side) const;
  const Halfplanes& cosHull(int lo, int hi) const { return cos_hull[static_cast<std::size_t>(lo * segments() + hi)]; }
  const Halfplanes& sinHull(int lo, int hi) const { return sin_hull[static_cast<std::size_t>(lo * segments() + hi)]; }
  /// Regions step k may use when nothing else is fixed (forward propagation from the stance).
  std::vector<int> allowedRegions(int k) const;
  /// Regions step k can use when step k-1 uses one of `from` (sorted, unique).
  std::vector<int> successorsOf(const std::vector<int>& from, int k) const;
  /// Regions step k-1 can use when step k uses one of `to` (sorted, unique).
  std::vector<int> predecessorsOf(const std::vector<int>& to, int k) const;
};

/// Builds the formulation; throws Error(Input) for invalid problems. Regions that are empty or
/// unbounded are dropped with a warning.
Formulation buildFormulation(const FootstepProblem& problem, const PlanOptions& options);

/// A continuous variable of a planned step (c, s: the rotation auxiliaries of a step as the next
/// step's stance).
enum class StepVar { X = 0, Y = 1, Z = 2, Yaw = 3, C = 4, S = 5 };

/// Variable layout of the n-step subproblem: step k (1-based) has x, y, z, yaw and, when k < n,
/// c, s (the rotation of step k as the next step's stance).
struct Layout {
  int n = 1;
  int size() const { return 6 * n - 2; }
  int x(int k) const { return 6 * (k - 1); }
  int y(int k) const { return 6 * (k - 1) + 1; }
  int z(int k) const { return 6 * (k - 1) + 2; }
  int yaw(int k) const { return 6 * (k - 1) + 3; }
  int c(int k) const { return 6 * (k - 1) + 4; }
  int s(int k) const { return 6 * (k - 1) + 5; }
  int col(int k, StepVar v) const { return 6 * (k - 1) + static_cast<int>(v); }
};

// --- the model's rows and cost terms, shared by every backend ---------------------------------
//
// Every constraint row and cost term of the MIQP is produced once, here, over symbolic step
// variables; the native branch-and-bound turns them into dense rows of the n-step subproblem and
// the oracle model (minlp_model.cpp) into big-M rows of the full model with trim binaries, so
// both solve literally the same model.

struct StepTerm {
  int step = 1;  ///< 1-based planned step
  StepVar var = StepVar::X;
  double coef = 0;
};

/// Linear expression sum(terms) + constant over step variables (the stance foot's values are
/// folded into the constant).
struct StepExpr {
  std::vector<StepTerm> terms;
  double constant = 0;
  void add(int step, StepVar var, double coef) { terms.push_back({step, var, coef}); }
};

/// expr <= 0, or expr == 0 when `equality`.
struct StepRow {
  StepExpr expr;
  bool equality = false;
};

/// weight * expr^2
struct CostSquare {
  double weight = 0;
  StepExpr expr;
};

/// Step k relative to its predecessor: reachability polygon facets, yaw and height change limits.
std::vector<StepRow> stepRows(const Formulation& f, int k);
/// Step k in region r: A [x y yaw] <= b, z on the plane.
std::vector<StepRow> regionRows(const Formulation& f, int k, int r);
/// Step k's rotation on segment q: yaw within the segment, (c, s) on its chord.
std::vector<StepRow> segmentRows(const Formulation& f, int k, int q);
/// Relaxation of "step k's rotation on one of segments lo..hi": convex hull of their chords.
std::vector<StepRow> segmentHullRows(const Formulation& f, int k, int lo, int hi);
/// Relaxation of "step k in one of `allowed`": convex hull of their xy projections, yaw and z ranges.
std::vector<StepRow> regionHullRows(const Formulation& f, int k, const std::vector<int>& allowed);
/// Displacement of step k from the nominal stance beside its predecessor, per axis x, y, z, yaw
/// (weighted by step_w).
std::vector<CostSquare> stepCost(const Formulation& f, int k);
/// Goal cost of step k's variables as the last foot of `side` (its target).
std::vector<CostSquare> goalCost(const Formulation& f, int k, Side side);
/// Goal cost when the stance foot itself is one of the last two feet (only one step taken).
double stanceGoalCost(const Formulation& f);
/// Regularisation reg_w (c_k^2 + s_k^2) of step k's rotation auxiliaries.
std::vector<CostSquare> rotationRegularisation(const Formulation& f, int k);

/// Objective 1/2 v^T H v + g^T v + constant of the n-step subproblem (trim cost included).
struct Objective {
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  double constant = 0;
};
Objective buildObjective(const Formulation& f, int n);

/// Row sets A v = b (equalities) and A v <= b (inequalities), grown row by row.
struct RowSet {
  int cols = 0;
  std::vector<Eigen::VectorXd> eq_rows, in_rows;
  std::vector<double> eq_rhs, in_rhs;
  Eigen::VectorXd& addEq(double rhs);
  Eigen::VectorXd& addIn(double rhs);
  void append(const RowSet& other);
  /// Appends shared model rows as dense rows of layout L.
  void add(const Layout& L, const std::vector<StepRow>& rows);
  void toMatrices(Eigen::MatrixXd& Aeq, Eigen::VectorXd& beq, Eigen::MatrixXd& Ain, Eigen::VectorXd& bin) const;
};

/// Constraints of the n-step subproblem that do not depend on region or segment choices:
/// stepRows of every step.
RowSet buildStaticRows(const Formulation& f, int n);
/// Dense forms of regionRows, regionHullRows and segmentRows / segmentHullRows (lo < hi).
void addRegionRows(const Formulation& f, const Layout& L, int k, int r, RowSet& rows);
void addRegionHullRows(const Formulation& f, const Layout& L, int k, const std::vector<int>& allowed, RowSet& rows);
void addSegmentRows(const Formulation& f, const Layout& L, int k, int lo, int hi, RowSet& rows);

/// Convex hull rows of a 2D point set (bounding box rows when degenerate).
Halfplanes hullRows(std::vector<Eigen::Vector2d> points);
/// Counter-clockwise convex hull of a 2D point set.
std::vector<Eigen::Vector2d> convexHull(std::vector<Eigen::Vector2d> points);
/// Euclidean distance between two convex polygons (0 when they overlap).
double polygonDistance(const std::vector<Eigen::Vector2d>& P, const std::vector<Eigen::Vector2d>& Q);

/// The footsteps of a subproblem solution.
std::vector<Footstep> extractSteps(const Formulation& f, int n, const Eigen::VectorXd& v,
                                   const std::vector<int>& region_of_step);

/// Model objective of explicit steps (c, s from the chord approximation) and whether they satisfy
/// every model constraint within `tol`; `reason` names the first violation.
std::optional<double> modelCost(const Formulation& f, const std::vector<Footstep>& steps, double tol,
                                std::string* reason = nullptr);

}  // namespace footfall::planning::detail
