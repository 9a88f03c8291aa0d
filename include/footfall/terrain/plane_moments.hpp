#pragma once
// Point moments of a cell set and the planes they give: accumulated once, added and subtracted
// (merging segments, prefix sums over grid rows), fitted in closed form or by eigen-solve.

#include <algorithm>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace footfall::terrain {

struct PlaneMoments {
  double n = 0.0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();  ///< sum of p p^T

  void add(const Eigen::Vector3d& p) {
    n += 1.0;
    sum += p;
    outer.noalias() += p * p.transpose();
  }
  void add(const PlaneMoments& o) {
    n += o.n;
    sum += o.sum;
    outer += o.outer;
  }
  /// The moments of this set without the subset `o`.
  PlaneMoments minus(const PlaneMoments& o) const {
    PlaneMoments d;
    d.n = n - o.n;
    d.sum = sum - o.sum;
    d.outer = outer - o.outer;
    return d;
  }

  /// Unit normal (sign arbitrary) of the total least-squares plane; nullopt for fewer than 3 or
  /// collinear points.
  std::optional<Eigen::Vector3d> normal() const {
    if (n < 3) return std::nullopt;
    const Eigen::Vector3d mean = sum / n;
    const Eigen::Matrix3d scatter = outer / n - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
    const Eigen::Vector3d ev = eig.eigenvalues();
    if (!(ev(1) > 1e-12 * std::max(1.0, ev(2)))) return std::nullopt;
    return Eigen::Vector3d(eig.eigenvectors().col(0));
  }

  struct HeightFit {
    Eigen::Vector3d normal;  ///< of z = a x + b y + c, pointing up
    double sse = 0.0;        ///< sum of squared vertical residuals
  };
  /// Least-squares height plane z = a x + b y + c in closed form (no eigen-solve: cheap enough
  /// for thousands of candidate subsets); nullopt for fewer than 3 points or points on a line.
  std::optional<HeightFit> heightFit() const {
    if (n < 3) return std::nullopt;
    const Eigen::Vector3d m = sum / n;
    const Eigen::Matrix3d c = outer / n - m * m.transpose();  // covariance of x, y, z
    const double det = c(0, 0) * c(1, 1) - c(0, 1) * c(0, 1);
    const double trace = c(0, 0) + c(1, 1);
    if (!(det > 1e-9 * trace * trace) || !(c(0, 0) > 0) || !(c(1, 1) > 0)) return std::nullopt;
    const double a = (c(1, 1) * c(0, 2) - c(0, 1) * c(1, 2)) / det, b = (c(0, 0) * c(1, 2) - c(0, 1) * c(0, 2)) / det;
    HeightFit f;
    f.normal = Eigen::Vector3d(-a, -b, 1.0).normalized();
    f.sse = std::max(0.0, n * (c(2, 2) - a * c(0, 2) - b * c(1, 2)));
    return f;
  }
};

}  // namespace footfall::terrain
