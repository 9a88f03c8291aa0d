#pragma once
// Dense convex quadratic programming on Eigen (no QP library is packaged on Debian 12).
//
//   minimise 1/2 x^T H x + g^T x   subject to  Aeq x = beq,  Ain x <= bin
//
// with H symmetric positive definite. Solved by the dual active-set method of Goldfarb and
// Idnani (Math. Programming 27, 1983): it starts at the unconstrained minimum and adds violated
// constraints one at a time, keeping the iterate dual feasible, so the objective never decreases
// and every intermediate value is a lower bound on the optimum. Branch-and-bound exploits this:
// a solve can stop as soon as that bound exceeds the incumbent (QpOptions::cutoff).
//
// H is factorised once per QpFactor and reused for every node of a search, since only the
// constraints change between nodes.

#include <limits>
#include <vector>

#include <Eigen/Core>

namespace footfall::planning {

enum class QpStatus {
  Optimal,
  Infeasible,  ///< the constraints admit no point
  Cutoff,      ///< the objective provably exceeds QpOptions::cutoff (solve stopped early)
  IterationLimit,
};

const char* toString(QpStatus s);

struct QpOptions {
  double cutoff = std::numeric_limits<double>::infinity();  ///< stop once objective >= cutoff
  double feasibility_tol = 1e-9;  ///< constraint violation accepted at the solution
  int max_iterations = 0;         ///< 0: 10 * (variables + constraints)
  /// Inequalities to try first, in this order, while they are violated (e.g. the active set of a
  /// similar problem solved before): each costs one row product instead of a scan of all rows.
  const std::vector<int>* hint = nullptr;
};

struct QpResult {
  QpStatus status = QpStatus::Infeasible;
  Eigen::VectorXd x;
  double objective = 0.0;  ///< 1/2 x^T H x + g^T x (at Cutoff: the lower bound reached)
  int iterations = 0;
  std::vector<int> active_inequalities;  ///< active inequalities at the end, in order of activation
};

/// Cholesky factor of H kept for repeated solves with different constraints.
class QpFactor {
 public:
  QpFactor() = default;
  /// Throws Error(Numeric) if H is not symmetric positive definite.
  explicit QpFactor(const Eigen::MatrixXd& H);
  int size() const { return static_cast<int>(J_.rows()); }
  const Eigen::MatrixXd& H() const { return H_; }
  /// J = L^{-T} with H = L L^T, so that J J^T = H^{-1}.
  const Eigen::MatrixXd& J() const { return J_; }

 private:
  Eigen::MatrixXd H_;
  Eigen::MatrixXd J_;
};

QpResult solveQp(const QpFactor& factor, const Eigen::VectorXd& g, const Eigen::Ref<const Eigen::MatrixXd>& Aeq,
                 const Eigen::Ref<const Eigen::VectorXd>& beq, const Eigen::Ref<const Eigen::MatrixXd>& Ain,
                 const Eigen::Ref<const Eigen::VectorXd>& bin, const QpOptions& options = {});

/// One constraint row a^T x (== or <=) rhs given by its nonzeros (the rows of the footstep model
/// touch a handful of the variables each). The arrays are not owned.
struct QpRow {
  const int* idx = nullptr;
  const double* val = nullptr;
  int nnz = 0;
  double rhs = 0;
  double dot(const Eigen::VectorXd& x) const {
    double s = 0;
    for (int t = 0; t < nnz; ++t) s += val[t] * x(idx[t]);
    return s;
  }
};

/// Rows stored by their nonzeros (compressed rows), e.g. built once and solved many times.
struct QpRowSet {
  std::vector<int> start{0}, idx;
  std::vector<double> val, rhs;
  int rows() const { return static_cast<int>(rhs.size()); }
  /// Appends the row a^T x (op) rhs, keeping its nonzero entries.
  void add(const Eigen::Ref<const Eigen::RowVectorXd>& a, double rhs);
  QpRow row(int i) const {
    const auto b = static_cast<std::size_t>(start[static_cast<std::size_t>(i)]);
    return {idx.data() + b, val.data() + b, start[static_cast<std::size_t>(i) + 1] - start[static_cast<std::size_t>(i)],
            rhs[static_cast<std::size_t>(i)]};
  }
};

/// The same solver over rows given by their nonzeros: each row product costs its nonzeros, not
/// the number of variables.
QpResult solveQp(const QpFactor& factor, const Eigen::VectorXd& g, const std::vector<QpRow>& eq, const std::vector<QpRow>& in,
                 const QpOptions& options = {});

}  // namespace footfall::planning
