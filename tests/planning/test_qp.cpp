#include <cmath>
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "footfall/core/error.hpp"
#include "footfall/planning/qp.hpp"

using namespace footfall::planning;

namespace {

// Brute force over active sets: the KKT point with feasible primal and non-negative multipliers
// of least objective.
double bruteForce(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::MatrixXd& Aeq, const Eigen::VectorXd& beq,
                  const Eigen::MatrixXd& Ain, const Eigen::VectorXd& bin, bool& feasible) {
  const int n = static_cast<int>(H.rows()), me = static_cast<int>(Aeq.rows()), mi = static_cast<int>(Ain.rows());
  double best = std::numeric_limits<double>::infinity();
  feasible = false;
  for (int mask = 0; mask < (1 << mi); ++mask) {
    std::vector<int> act;
    for (int i = 0; i < mi; ++i)
      if (mask & (1 << i)) act.push_back(i);
    const int m = me + static_cast<int>(act.size());
    if (m > n) continue;
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + m, n + m);
    Eigen::VectorXd rhs(n + m);
    K.topLeftCorner(n, n) = H;
    rhs.head(n) = -g;
    for (int i = 0; i < me; ++i) {
      K.block(n + i, 0, 1, n) = Aeq.row(i);
      K.block(0, n + i, n, 1) = Aeq.row(i).transpose();
      rhs(n + i) = beq(i);
    }
    for (std::size_t j = 0; j < act.size(); ++j) {
      const int r = n + me + static_cast<int>(j);
      K.block(r, 0, 1, n) = Ain.row(act[j]);
      K.block(0, r, n, 1) = Ain.row(act[j]).transpose();
      rhs(r) = bin(act[j]);
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
    if (!lu.isInvertible()) continue;
    const Eigen::VectorXd sol = lu.solve(rhs);
    const Eigen::VectorXd x = sol.head(n);
    bool ok = ((Ain * x - bin).array() <= 1e-9).all();
    for (std::size_t j = 0; j < act.size(); ++j) ok = ok && sol(n + me + static_cast<int>(j)) >= -1e-9;  // multiplier of A x <= b
    if (!ok) continue;
    feasible = true;
    best = std::min(best, 0.5 * x.dot(H * x) + g.dot(x));
  }
  return best;
}

}  // namespace

TEST(Qp, MatchesActiveSetEnumerationOnRandomProblems) {
  std::mt19937 rng(7);
  std::normal_distribution<double> N(0.0, 1.0);
  int feasible_count = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 2 + trial % 4, me = trial % 2, mi = 3 + trial % 6;
    Eigen::MatrixXd B(n, n);
    for (int i = 0; i < n * n; ++i) B.data()[i] = N(rng);
    const Eigen::MatrixXd H = B * B.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd g(n), beq(me), bin(mi);
    Eigen::MatrixXd Aeq(me, n), Ain(mi, n);
    for (int i = 0; i < n; ++i) g(i) = 3 * N(rng);
    for (int i = 0; i < me * n; ++i) Aeq.data()[i] = N(rng);
    for (int i = 0; i < me; ++i) beq(i) = N(rng);
    for (int i = 0; i < mi * n; ++i) Ain.data()[i] = N(rng);
    for (int i = 0; i < mi; ++i) bin(i) = N(rng) + (trial % 3 == 0 ? -1.5 : 0.5);
    bool feasible = false;
    const double expected = bruteForce(H, g, Aeq, beq, Ain, bin, feasible);
    const QpResult r = solveQp(QpFactor(H), g, Aeq, beq, Ain, bin);
    if (feasible) {
      ++feasible_count;
      ASSERT_EQ(r.status, QpStatus::Optimal) << "trial " << trial;
      EXPECT_NEAR(r.objective, expected, 1e-7 * std::max(1.0, std::abs(expected))) << "trial " << trial;
      EXPECT_LE((Ain * r.x - bin).maxCoeff(), 1e-8);
      if (me > 0) {
        EXPECT_LE((Aeq * r.x - beq).cwiseAbs().maxCoeff(), 1e-8);
      }
    } else {
      EXPECT_EQ(r.status, QpStatus::Infeasible) << "trial " << trial;
    }
  }
  EXPECT_GT(feasible_count, 50);  // both branches exercised
}

TEST(Qp, CutoffStopsEarlyWithAValidBound) {
  const Eigen::MatrixXd H = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::VectorXd g = Eigen::VectorXd::Zero(2);
  Eigen::MatrixXd Ain(2, 2);
  Ain << -1, 0, 0, -1;  // x >= 1, y >= 1  -> optimum 1 at (1, 1)
  const Eigen::VectorXd bin = -Eigen::VectorXd::Ones(2);
  const QpFactor F(H);
  const QpResult full = solveQp(F, g, Eigen::MatrixXd(0, 2), Eigen::VectorXd(0), Ain, bin);
  ASSERT_EQ(full.status, QpStatus::Optimal);
  EXPECT_NEAR(full.objective, 1.0, 1e-12);
  QpOptions opt;
  opt.cutoff = 0.4;
  const QpResult cut = solveQp(F, g, Eigen::MatrixXd(0, 2), Eigen::VectorXd(0), Ain, bin, opt);
  EXPECT_EQ(cut.status, QpStatus::Cutoff);
  EXPECT_GE(cut.objective, 0.4);
  EXPECT_LE(cut.objective, 1.0 + 1e-12);
}

TEST(Qp, RejectsIndefiniteHessianAndBadSizes) {
  Eigen::MatrixXd H(2, 2);
  H << 1, 0, 0, -1;
  EXPECT_THROW(QpFactor{H}, footfall::Error);
  const QpFactor F(Eigen::MatrixXd::Identity(2, 2));
  EXPECT_THROW(solveQp(F, Eigen::VectorXd::Zero(3), Eigen::MatrixXd(0, 2), Eigen::VectorXd(0), Eigen::MatrixXd(0, 2), Eigen::VectorXd(0)),
               footfall::Error);
}
