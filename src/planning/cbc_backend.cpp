// CBC oracle: the MIQP of minlp_model.hpp with each squared term w e^2 replaced by w t, t above
// tangents of e^2 (a piecewise-linear outer approximation), solved as a MILP. Its optimum is a
// lower bound on the MIQP's; its plan is re-scored with the exact objective by the caller.

#include <algorithm>
#include <chrono>
#include <cmath>

#include <CbcModel.hpp>
#include <CoinPackedMatrix.hpp>
#include <CoinPackedVector.hpp>
#include <OsiClpSolverInterface.hpp>

#include "backends.hpp"
#include "footfall/core/error.hpp"
#include "minlp_model.hpp"

namespace footfall::planning::detail {

SearchOutcome solveCbc(const Formulation& f, const PlanningConfig& cfg, std::chrono::steady_clock::time_point deadline) {
  SearchOutcome out;
  if (f.regions.empty()) {
    out.status = PlanStatus::Infeasible;
    out.reason = "no usable regions";
    return out;
  }
  const MinlpModel m = buildMinlp(f);
  const int n0 = m.size();
  const int nsq = static_cast<int>(m.squares.size());
  const int ncols = n0 + nsq;
  std::vector<double> collb(m.lower), colub(m.upper), obj(static_cast<std::size_t>(ncols), 0.0);
  for (int j = 0; j < nsq; ++j) {
    collb.push_back(0.0);
    colub.push_back(COIN_DBL_MAX);
    obj[static_cast<std::size_t>(n0 + j)] = m.squares[static_cast<std::size_t>(j)].first;
  }
  for (const auto& [i, a] : m.linear) obj[static_cast<std::size_t>(i)] += a;
  CoinPackedMatrix matrix(false, 0, 0);
  matrix.setDimensions(0, ncols);
  std::vector<double> rowlb, rowub;
  auto inf = [](double v) { return v >= 1e19 ? COIN_DBL_MAX : v <= -1e19 ? -COIN_DBL_MAX : v; };
  for (std::size_t r = 0; r < m.rows.size(); ++r) {
    CoinPackedVector row;
    std::vector<std::pair<int, double>> terms = m.rows[r].terms;
    std::sort(terms.begin(), terms.end());
    for (std::size_t i = 0; i < terms.size(); ++i) {
      if (i + 1 < terms.size() && terms[i + 1].first == terms[i].first) {
        terms[i + 1].second += terms[i].second;
        continue;
      }
      row.insert(terms[i].first, terms[i].second);
    }
    matrix.appendRow(row);
    rowlb.push_back(inf(m.row_lo[r]));
    rowub.push_back(inf(m.row_hi[r]));
  }
  // Tangents of e^2 at points spread geometrically over the range a term can take.
  std::vector<double> points{0.0};
  for (double p = 0.005; p < 20; p *= 1.6) {
    points.push_back(p);
    points.push_back(-p);
  }
  for (int j = 0; j < nsq; ++j) {
    const SparseLin& e = m.squares[static_cast<std::size_t>(j)].second;
    for (double p : points) {
      // t >= 2 p e - p^2  <=>  t - 2 p (lin) >= 2 p c - p^2
      CoinPackedVector row;
      row.insert(n0 + j, 1.0);
      for (const auto& [i, a] : e.terms) row.insert(i, -2 * p * a);
      matrix.appendRow(row);
      rowlb.push_back(2 * p * e.constant - p * p);
      rowub.push_back(COIN_DBL_MAX);
    }
  }
  OsiClpSolverInterface solver;
  solver.messageHandler()->setLogLevel(0);
  solver.loadProblem(matrix, collb.data(), colub.data(), obj.data(), rowlb.data(), rowub.data());
  for (int i = 0; i < n0; ++i)
    if (m.binary[static_cast<std::size_t>(i)]) solver.setInteger(i);
  CbcModel model(solver);
  model.setLogLevel(0);
  model.messageHandler()->setLogLevel(0);
  model.setMaximumSeconds(std::max(0.01, std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count()));
  model.setAllowableFractionGap(std::max(1e-7, 0.1 * cfg.mip_gap));
  model.setAllowableGap(1e-7);
  try {
    model.branchAndBound();
  } catch (const std::exception& e) {
    fail(ErrorCategory::Numeric, "CBC failed: {}", e.what());
  }
  out.nodes = model.getNodeCount();
  if (model.bestSolution()) {
    const std::vector<double> v(model.bestSolution(), model.bestSolution() + n0);
    out.steps = minlpSteps(f, m, v);
    out.objective = model.getObjValue() + m.constant;
    // The MILP bound is a valid lower bound on the MIQP (tangents under-estimate the squares).
    out.lower_bound = model.getBestPossibleObjValue() + m.constant;
    out.status = model.isProvenOptimal() ? PlanStatus::Optimal : PlanStatus::Feasible;
    out.reason = "optimal for the linearised objective; re-scored with the exact one";
  } else if (model.isProvenInfeasible()) {
    out.status = PlanStatus::Infeasible;
    out.reason = "CBC proved the model infeasible";
  } else {
    out.status = PlanStatus::Timeout;
    out.reason = "CBC found no plan within the time limit";
  }
  return out;
}

}  // namespace footfall::planning::detail
