// Bonmin oracle: the MIQP of minlp_model.hpp behind Bonmin's TMINLP interface. The COIN-OR
// headers stay in this file.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>

#include <BonBonminSetup.hpp>
#include <BonCbc.hpp>
#include <BonTMINLP.hpp>

#include "backends.hpp"
#include "footfall/core/error.hpp"
#include "minlp_model.hpp"

namespace footfall::planning::detail {

namespace {

using Ipopt::Index;
using Ipopt::Number;

class FootstepTminlp : public Bonmin::TMINLP {
 public:
  explicit FootstepTminlp(const MinlpModel& m) : m_(m) {
    // Constraint Jacobian (constant) and objective Hessian (constant) in triplet form.
    for (std::size_t r = 0; r < m.rows.size(); ++r) {
      std::map<int, double> merged;
      for (const auto& [i, a] : m.rows[r].terms) merged[i] += a;
      for (const auto& [i, a] : merged) {
        jac_row_.push_back(static_cast<Index>(r));
        jac_col_.push_back(i);
        jac_val_.push_back(a);
      }
    }
    std::map<std::pair<int, int>, double> h;
    for (const auto& [w, lin] : m.squares)
      for (const auto& [i, a] : lin.terms)
        for (const auto& [j, b] : lin.terms)
          if (i >= j) h[{i, j}] += 2 * w * a * b;
    for (const auto& [ij, v] : h) {
      h_row_.push_back(ij.first);
      h_col_.push_back(ij.second);
      h_val_.push_back(v);
    }
  }

  bool get_variables_types(Index n, VariableType* types) override {
    for (Index i = 0; i < n; ++i) types[i] = m_.binary[static_cast<std::size_t>(i)] ? BINARY : CONTINUOUS;
    return true;
  }
  bool get_variables_linearity(Index n, Ipopt::TNLP::LinearityType* types) override {
    for (Index i = 0; i < n; ++i) types[i] = m_.binary[static_cast<std::size_t>(i)] ? Ipopt::TNLP::LINEAR : Ipopt::TNLP::NON_LINEAR;
    return true;
  }
  bool get_constraints_linearity(Index m, Ipopt::TNLP::LinearityType* types) override {
    for (Index i = 0; i < m; ++i) types[i] = Ipopt::TNLP::LINEAR;
    return true;
  }
  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, Ipopt::TNLP::IndexStyleEnum& index_style) override {
    n = m_.size();
    m = static_cast<Index>(m_.rows.size());
    nnz_jac_g = static_cast<Index>(jac_val_.size());
    nnz_h_lag = static_cast<Index>(h_val_.size());
    index_style = Ipopt::TNLP::C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = m_.lower[static_cast<std::size_t>(i)];
      x_u[i] = m_.upper[static_cast<std::size_t>(i)];
    }
    for (Index i = 0; i < m; ++i) {
      g_l[i] = m_.row_lo[static_cast<std::size_t>(i)];
      g_u[i] = m_.row_hi[static_cast<std::size_t>(i)];
    }
    return true;
  }
  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    for (Index i = 0; i < n; ++i)
      x[i] = std::clamp(0.0, m_.lower[static_cast<std::size_t>(i)], m_.upper[static_cast<std::size_t>(i)]);
    return true;
  }
  bool eval_f(Index n, const Number* x, bool, Number& obj_value) override {
    obj_value = m_.objective(std::vector<double>(x, x + n));
    return true;
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad_f) override {
    std::fill(grad_f, grad_f + n, 0.0);
    for (const auto& [w, lin] : m_.squares) {
      double e = lin.constant;
      for (const auto& [i, a] : lin.terms) e += a * x[i];
      for (const auto& [i, a] : lin.terms) grad_f[i] += 2 * w * e * a;
    }
    for (const auto& [i, a] : m_.linear) grad_f[i] += a;
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    for (Index r = 0; r < m; ++r) {
      double v = 0;
      for (const auto& [i, a] : m_.rows[static_cast<std::size_t>(r)].terms) v += a * x[i];
      g[r] = v;
    }
    return true;
  }
  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index* iRow, Index* jCol, Number* values) override {
    if (values == nullptr) {
      std::copy(jac_row_.begin(), jac_row_.end(), iRow);
      std::copy(jac_col_.begin(), jac_col_.end(), jCol);
    } else {
      std::copy(jac_val_.begin(), jac_val_.end(), values);
    }
    return true;
  }
  bool eval_h(Index, const Number*, bool, Number obj_factor, Index, const Number*, bool, Index, Index* iRow, Index* jCol,
              Number* values) override {
    if (values == nullptr) {
      std::copy(h_row_.begin(), h_row_.end(), iRow);
      std::copy(h_col_.begin(), h_col_.end(), jCol);
    } else {
      for (std::size_t i = 0; i < h_val_.size(); ++i) values[i] = obj_factor * h_val_[i];
    }
    return true;
  }
  void finalize_solution(TMINLP::SolverReturn status, Index n, const Number* x, Number obj_value) override {
    status_ = status;
    if (x) solution_.assign(x, x + n);
    objective_ = obj_value;
  }
  const BranchingInfo* branchingInfo() const override { return nullptr; }
  const SosInfo* sosConstraints() const override { return nullptr; }

  TMINLP::SolverReturn status_ = TMINLP::MINLP_ERROR;
  std::vector<double> solution_;
  double objective_ = 0;

 private:
  const MinlpModel& m_;
  std::vector<Index> jac_row_, jac_col_, h_row_, h_col_;
  std::vector<double> jac_val_, h_val_;
};

}  // namespace

SearchOutcome solveBonmin(const Formulation& f, const PlanningConfig& cfg, std::chrono::steady_clock::time_point deadline) {
  SearchOutcome out;
  if (f.regions.empty()) {
    out.status = PlanStatus::Infeasible;
    out.reason = "no usable regions";
    return out;
  }
  const MinlpModel model = buildMinlp(f);
  Ipopt::SmartPtr<FootstepTminlp> tminlp = new FootstepTminlp(model);
  const double seconds = std::max(0.01, std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count());
  try {
    Bonmin::BonminSetup bonmin;
    bonmin.initializeOptionsAndJournalist();
    auto opts = bonmin.options();
    // Silence every journal (library code never prints to stdout).
    opts->SetIntegerValue("print_level", 0);
    opts->SetStringValue("sb", "yes");
    opts->SetIntegerValue("bonmin.bb_log_level", 0);
    opts->SetIntegerValue("bonmin.nlp_log_level", 0);
    opts->SetIntegerValue("bonmin.lp_log_level", 0);
    opts->SetIntegerValue("bonmin.milp_log_level", 0);
    opts->SetIntegerValue("bonmin.oa_log_level", 0);
    opts->SetIntegerValue("bonmin.fp_log_level", 0);
    // The model is convex (linear rows, convex quadratic cost), so B-OA's outer-approximation
    // decomposition is exact: it alternates a MILP over the linearisations with fixed-integer
    // QPs until their bounds meet (docs/planner.md, "Backends").
    opts->SetStringValue("bonmin.algorithm", cfg.bonmin_algorithm);
    // Pseudo-cost branching trips an assertion in CBC 2.10 on some of these models; most-fractional
    // does not.
    opts->SetStringValue("bonmin.variable_selection", "most-fractional");
    // The model's constraints are linear and its Hessian constant: tell Ipopt.
    opts->SetStringValue("hessian_constant", "yes");
    opts->SetStringValue("jac_c_constant", "yes");
    opts->SetStringValue("jac_d_constant", "yes");
    opts->SetStringValue("mu_strategy", "adaptive");
    opts->SetNumericValue("bonmin.time_limit", seconds);
    opts->SetNumericValue("bonmin.allowable_fraction_gap", std::max(1e-7, 0.1 * cfg.mip_gap));
    opts->SetNumericValue("bonmin.allowable_gap", 1e-7);
    opts->SetNumericValue("bonmin.integer_tolerance", 1e-7);
    bonmin.initialize(Ipopt::GetRawPtr(tminlp));
    Bonmin::Bab bb;
    bb(bonmin);
    out.nodes = bb.numNodes();
    const auto status = bb.mipStatus();
    if ((status == Bonmin::Bab::FeasibleOptimal || status == Bonmin::Bab::Feasible) && bb.bestSolution()) {
      const std::vector<double> v(bb.bestSolution(), bb.bestSolution() + model.size());
      out.steps = minlpSteps(f, model, v);
      out.objective = bb.bestObj();
      out.lower_bound = status == Bonmin::Bab::FeasibleOptimal ? bb.bestObj() : bb.bestBound();
      out.status = status == Bonmin::Bab::FeasibleOptimal ? PlanStatus::Optimal : PlanStatus::Feasible;
      if (out.status == PlanStatus::Feasible) out.reason = "Bonmin stopped before proving optimality";
    } else if (status == Bonmin::Bab::ProvenInfeasible) {
      out.status = PlanStatus::Infeasible;
      out.reason = "Bonmin proved the model infeasible";
    } else {
      out.status = PlanStatus::Timeout;
      out.reason = "Bonmin found no plan within the time limit";
    }
  } catch (const std::exception& e) {
    fail(ErrorCategory::Numeric, "Bonmin failed: {}", e.what());
  } catch (...) {
    fail(ErrorCategory::Numeric, "Bonmin failed with an unknown COIN-OR exception");
  }
  return out;
}

}  // namespace footfall::planning::detail
