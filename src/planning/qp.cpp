#include "footfall/planning/qp.hpp"

#include <cmath>
#include <vector>

#include <Eigen/Cholesky>

#include "footfall/core/error.hpp"

namespace footfall::planning {

const char* toString(QpStatus s) {
  switch (s) {
    case QpStatus::Optimal: return "optimal";
    case QpStatus::Infeasible: return "infeasible";
    case QpStatus::Cutoff: return "cutoff";
    case QpStatus::IterationLimit: return "iteration_limit";
  }
  return "unknown";
}

QpFactor::QpFactor(const Eigen::MatrixXd& H) : H_(H) {
  if (H.rows() != H.cols() || H.rows() == 0) fail(ErrorCategory::Numeric, "QP Hessian must be square and non-empty");
  if (!H.allFinite()) fail(ErrorCategory::Numeric, "QP Hessian has non-finite entries");
  Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (H + H.transpose()));
  if (llt.info() != Eigen::Success) fail(ErrorCategory::Numeric, "QP Hessian is not positive definite");
  const Eigen::MatrixXd L = llt.matrixL();
  // J = L^{-T}: solve L^T J = I.
  J_ = L.transpose().triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(H.rows(), H.cols()));
}

void QpRowSet::add(const Eigen::Ref<const Eigen::RowVectorXd>& a, double b) {
  for (Eigen::Index j = 0; j < a.size(); ++j)
    if (a(j) != 0.0) {
      idx.push_back(static_cast<int>(j));
      val.push_back(a(j));
    }
  start.push_back(static_cast<int>(idx.size()));
  rhs.push_back(b);
}

namespace {

// Working state of the Goldfarb-Idnani iteration. J is updated by orthogonal transformations so
// that J^T N_active = [R; 0] with R upper triangular (the "QR" of the active normals in the
// metric of H^{-1}).
struct GiState {
  int n = 0;
  Eigen::MatrixXd J;
  Eigen::MatrixXd R;
  Eigen::VectorXd w;  // scratch
  int iq = 0;
  double R_norm = 1.0;

  // Appends the constraint whose transformed normal is d (= J^T n): one Householder reflection
  // of J's trailing columns maps d's tail onto its first entry. False if the constraint is
  // linearly dependent on the active set.
  bool add(Eigen::VectorXd& d) {
    const int m = n - iq;
    if (m > 1) {
      auto v = d.segment(iq, m);
      const double norm = v.norm();
      if (norm > 0.0) {
        const double alpha = v(0) > 0 ? -norm : norm;
        v(0) -= alpha;  // v = tail - alpha e1, reflection maps tail to alpha e1
        const double vv = v.squaredNorm();
        if (vv > 0.0) {
          auto J2 = J.rightCols(m);
          w.head(n).noalias() = J2 * v;
          J2.noalias() -= (2.0 / vv) * w.head(n) * v.transpose();
        }
        v.setZero();
        v(0) = alpha;
      }
    }
    ++iq;
    R.col(iq - 1).head(iq) = d.head(iq);
    if (std::abs(d(iq - 1)) <= std::numeric_limits<double>::epsilon() * R_norm) {
      --iq;  // degenerate: undo (the column is ignored since iq shrank)
      return false;
    }
    R_norm = std::max(R_norm, std::abs(d(iq - 1)));
    return true;
  }

  // Removes the active constraint at position qq (columns after it shift left).
  void remove(int qq) {
    for (int i = qq; i < iq - 1; ++i) R.col(i) = R.col(i + 1);
    R.col(iq - 1).setZero();
    --iq;
    if (iq == 0) return;
    for (int j = qq; j < iq; ++j) {
      double cc = R(j, j), ss = R(j + 1, j);
      const double h = std::sqrt(cc * cc + ss * ss);  // rows are well scaled: no overflow guard needed
      if (h == 0.0) continue;
      cc /= h;
      ss /= h;
      R(j + 1, j) = 0.0;
      R(j, j) = h;
      // Reflection [[cc, ss], [ss, -cc]] on rows j, j+1 of R and columns j, j+1 of J.
      for (int k = j + 1; k < iq; ++k) {
        const double t1 = R(j, k), t2 = R(j + 1, k);
        R(j, k) = cc * t1 + ss * t2;
        R(j + 1, k) = ss * t1 - cc * t2;
      }
      auto a = J.col(j);
      auto b = J.col(j + 1);
      w.head(n) = cc * a + ss * b;
      b = ss * a - cc * b;
      a = w.head(n);
    }
  }

  // d = J^T np (np given by its nonzeros), z = J2 d2 (primal step direction), r = R^{-1} d1
  // (dual step direction).
  void directions(const QpRow& np, double sign, Eigen::VectorXd& d, Eigen::VectorXd& z, Eigen::VectorXd& r) const {
    d.setZero();
    for (int t = 0; t < np.nnz; ++t) d.noalias() += (sign * np.val[t]) * J.row(np.idx[t]).transpose();
    z.noalias() = J.rightCols(n - iq) * d.tail(n - iq);
    // Back substitution by columns (contiguous in R); small sizes, no blocking needed.
    r.head(iq) = d.head(iq);
    for (int j = iq - 1; j >= 0; --j) {
      r(j) /= R(j, j);
      const double rj = r(j);
      const double* col = R.data() + static_cast<Eigen::Index>(j) * n;
      for (int i = 0; i < j; ++i) r(i) -= rj * col[i];
    }
  }
};

double sparseDot(const QpRow& row, const Eigen::VectorXd& v) { return row.dot(v); }

}  // namespace

QpResult solveQp(const QpFactor& factor, const Eigen::VectorXd& g, const Eigen::Ref<const Eigen::MatrixXd>& Aeq,
                 const Eigen::Ref<const Eigen::VectorXd>& beq, const Eigen::Ref<const Eigen::MatrixXd>& Ain,
                 const Eigen::Ref<const Eigen::VectorXd>& bin, const QpOptions& options) {
  const int n = factor.size();
  const int me = static_cast<int>(Aeq.rows());
  const int mi = static_cast<int>(Ain.rows());
  if (g.size() != n || (me > 0 && Aeq.cols() != n) || beq.size() != me || (mi > 0 && Ain.cols() != n) ||
      bin.size() != mi)
    fail(ErrorCategory::Internal, "QP dimensions disagree (n={}, g={}, Aeq={}x{}, beq={}, Ain={}x{}, bin={})", n,
         g.size(), Aeq.rows(), Aeq.cols(), beq.size(), Ain.rows(), Ain.cols(), bin.size());
  QpRowSet eqs, ins;
  for (int i = 0; i < me; ++i) eqs.add(Aeq.row(i), beq(i));
  for (int i = 0; i < mi; ++i) ins.add(Ain.row(i), bin(i));
  std::vector<QpRow> eq, in;
  for (int i = 0; i < me; ++i) eq.push_back(eqs.row(i));
  for (int i = 0; i < mi; ++i) in.push_back(ins.row(i));
  return solveQp(factor, g, eq, in, options);
}

QpResult solveQp(const QpFactor& factor, const Eigen::VectorXd& g, const std::vector<QpRow>& Aeq, const std::vector<QpRow>& Ain,
                 const QpOptions& options) {
  const int n = factor.size();
  const int me = static_cast<int>(Aeq.size());
  const int mi = static_cast<int>(Ain.size());
  if (g.size() != n) fail(ErrorCategory::Internal, "QP dimensions disagree (n={}, g={})", n, g.size());
  for (const auto* rows : {&Aeq, &Ain})
    for (const QpRow& row : *rows)
      for (int t = 0; t < row.nnz; ++t)
        if (row.idx[t] < 0 || row.idx[t] >= n) fail(ErrorCategory::Internal, "QP row refers to variable {} of {}", row.idx[t], n);
  const int max_iterations = options.max_iterations > 0 ? options.max_iterations : 10 * (n + me + mi) + 10;

  QpResult result;
  GiState s;
  s.n = n;
  s.J = factor.J();
  s.R = Eigen::MatrixXd::Zero(n, n);
  s.w.resize(n);
  // Unconstrained minimum x = -H^{-1} g.
  Eigen::VectorXd x = -(s.J * (s.J.transpose() * g));
  double f = 0.5 * g.dot(x);

  std::vector<int> active;  // constraint ids: 0..me-1 equalities, me.. inequalities
  std::vector<double> u;    // their multipliers
  active.reserve(static_cast<std::size_t>(n));
  u.reserve(static_cast<std::size_t>(n));
  Eigen::VectorXd d(n), z(n), r(n);

  auto finish = [&](QpStatus status) {
    result.status = status;
    if (status == QpStatus::Optimal) f = 0.5 * x.dot(factor.H() * x) + g.dot(x);
    result.objective = f;
    for (int id : active)
      if (id >= me) result.active_inequalities.push_back(id - me);
    result.x = x;
    return result;
  };
  auto rowNorm2 = [](const QpRow& row) {
    double s2 = 0;
    for (int t = 0; t < row.nnz; ++t) s2 += row.val[t] * row.val[t];
    return s2;
  };

  // Equalities: each is added with a full step (no sign condition on its multiplier).
  for (int i = 0; i < me; ++i) {
    const QpRow& np = Aeq[static_cast<std::size_t>(i)];
    s.directions(np, 1.0, d, z, r);
    const double violation = sparseDot(np, x) - np.rhs;
    const double zn = sparseDot(np, z);
    if (z.squaredNorm() <= 1e-24 * std::max(1.0, rowNorm2(np))) {
      // Dependent on the equalities already active: consistent ones are redundant.
      if (std::abs(violation) > options.feasibility_tol * std::max(1.0, std::abs(np.rhs))) return finish(QpStatus::Infeasible);
      continue;
    }
    const double t2 = -violation / zn;
    x += t2 * z;
    f += 0.5 * t2 * t2 * zn;
    for (int k = 0; k < s.iq; ++k) u[static_cast<std::size_t>(k)] -= t2 * r(k);
    if (!s.add(d)) continue;
    active.push_back(i);
    u.push_back(t2);
  }
  const int num_eq_active = s.iq;

  std::vector<char> is_active(static_cast<std::size_t>(mi), 0);
  std::size_t hint_pos = 0;
  for (int it = 0;; ++it) {
    if (it >= max_iterations) return finish(QpStatus::IterationLimit);
    result.iterations = it;
    if (f >= options.cutoff) return finish(QpStatus::Cutoff);
    // Step 1: a violated inactive inequality.
    if (mi == 0) return finish(QpStatus::Optimal);
    int p = -1;
    double sp = 0.0;
    // Any violated inequality may enter the active set (the dual method stays dual feasible):
    // hinted ones first, then the most violated of all.
    while (options.hint && hint_pos < options.hint->size()) {
      const int h = (*options.hint)[hint_pos++];
      if (h < 0 || h >= mi || is_active[static_cast<std::size_t>(h)]) continue;
      const QpRow& row = Ain[static_cast<std::size_t>(h)];
      const double sh = row.rhs - sparseDot(row, x);
      if (sh < -options.feasibility_tol) {
        p = h;
        sp = sh;
        break;
      }
    }
    if (p < 0) {
      double worst = -options.feasibility_tol;
      for (int i = 0; i < mi; ++i) {
        if (is_active[static_cast<std::size_t>(i)]) continue;
        const QpRow& row = Ain[static_cast<std::size_t>(i)];
        const double sl = row.rhs - sparseDot(row, x);
        if (sl < worst) {
          worst = sl;
          p = i;
        }
      }
      if (p < 0) return finish(QpStatus::Optimal);
      sp = worst;
    }
    const QpRow& prow = Ain[static_cast<std::size_t>(p)];
    const double np_norm2 = rowNorm2(prow);
    double u_plus = 0.0;
    // Step 2: move towards satisfying p, dropping active inequalities whose multipliers hit 0.
    for (int inner = 0;; ++inner) {
      if (it + inner >= max_iterations) return finish(QpStatus::IterationLimit);
      s.directions(prow, -1.0, d, z, r);  // the normal of -a^T x >= -b
      double t1 = std::numeric_limits<double>::infinity();
      int l = -1;
      for (int k = num_eq_active; k < s.iq; ++k) {
        if (r(k) > 0.0) {
          const double ratio = u[static_cast<std::size_t>(k)] / r(k);
          if (ratio < t1) {
            t1 = ratio;
            l = k;
          }
        }
      }
      const double zn = -sparseDot(prow, z);
      const bool z_zero = z.squaredNorm() <= 1e-24 * std::max(1.0, np_norm2) || zn <= 0.0;
      const double t2 = z_zero ? std::numeric_limits<double>::infinity() : -sp / zn;
      const double t = std::min(t1, t2);
      if (!std::isfinite(t)) return finish(QpStatus::Infeasible);
      if (z_zero) {
        // Dual step only: the primal point stays, a multiplier reaches zero.
        for (int k = 0; k < s.iq; ++k) u[static_cast<std::size_t>(k)] -= t * r(k);
        u_plus += t;
        is_active[static_cast<std::size_t>(active[static_cast<std::size_t>(l)] - me)] = 0;
        active.erase(active.begin() + l);
        u.erase(u.begin() + l);
        s.remove(l);
        continue;
      }
      x += t * z;
      f += t * zn * (0.5 * t + u_plus);
      for (int k = 0; k < s.iq; ++k) u[static_cast<std::size_t>(k)] -= t * r(k);
      u_plus += t;
      if (t2 <= t1) {
        // Full step: p becomes active.
        if (s.add(d)) {
          active.push_back(me + p);
          u.push_back(u_plus);
          is_active[static_cast<std::size_t>(p)] = 1;
        }
        break;
      }
      // Partial step: drop the blocking constraint and continue with p.
      is_active[static_cast<std::size_t>(active[static_cast<std::size_t>(l)] - me)] = 0;
      active.erase(active.begin() + l);
      u.erase(u.begin() + l);
      s.remove(l);
      sp = prow.rhs - sparseDot(prow, x);
      if (f >= options.cutoff) return finish(QpStatus::Cutoff);
    }
  }
}

}  // namespace footfall::planning
