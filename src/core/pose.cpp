#include "footfall/core/pose.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>

#include "footfall/core/angles.hpp"

namespace footfall {

Eigen::Matrix3d rotationFromRPY(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Isometry3d poseFromXYZRPY(double x, double y, double z, double roll, double pitch, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotationFromRPY(roll, pitch, yaw);
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

Eigen::Isometry3d poseFromXYZRPY(const XYZRPY& p) {
  return poseFromXYZRPY(p.x, p.y, p.z, p.roll, p.pitch, p.yaw);
}

XYZRPY toXYZRPY(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d& R = T.linear();
  XYZRPY out;
  out.x = T.translation().x();
  out.y = T.translation().y();
  out.z = T.translation().z();
  // R(2,0) = -sin(pitch), |cos(pitch)| = |(R00, R10)|; atan2 stays accurate near ±90 deg
  // where asin loses half its digits.
  const double cp = std::hypot(R(0, 0), R(1, 0));
  out.pitch = std::atan2(-R(2, 0), cp);
  if (cp > 1e-12) {
    out.roll = std::atan2(R(2, 1), R(2, 2));
    out.yaw = std::atan2(R(1, 0), R(0, 0));
  } else {
    // Gimbal lock: only yaw -/+ roll is observable; report roll = 0.
    out.roll = 0.0;
    out.yaw = std::atan2(-R(0, 1), R(1, 1));
  }
  out.roll = wrapAngle(out.roll);
  out.yaw = wrapAngle(out.yaw);
  return out;
}

double yawOf(const Eigen::Matrix3d& R) {
  const double c = R(0, 0), s = R(1, 0);
  if (std::hypot(c, s) > 1e-9) return wrapAngle(std::atan2(s, c));
  // x axis vertical: fall back to the heading of the y axis minus 90 deg.
  return wrapAngle(std::atan2(R(1, 1), R(0, 1)) - kPi / 2);
}

double yawOf(const Eigen::Isometry3d& T) { return yawOf(Eigen::Matrix3d(T.linear())); }

Eigen::Isometry3d yawOnly(const Eigen::Isometry3d& T) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::AngleAxisd(yawOf(T), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  out.translation() = T.translation();
  return out;
}

Eigen::Isometry3d poseFromXYYaw(double x, double y, double yaw, double z) {
  return poseFromXYZRPY(x, y, z, 0.0, 0.0, yaw);
}

double rotationDistance(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B) {
  // Via the quaternion: 2 atan2(|v|, |w|) is accurate for tiny angles, unlike acos of the trace.
  const Eigen::Quaterniond q(Eigen::Matrix3d(A.linear().transpose() * B.linear()));
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

double translationDistance(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B) {
  return (A.translation() - B.translation()).norm();
}

Eigen::Isometry3d orthonormalized(const Eigen::Isometry3d& T) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(T.linear(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) *= -1.0;
    R = U * svd.matrixV().transpose();
  }
  Eigen::Isometry3d out = T;
  out.linear() = R;
  return out;
}

}  // namespace footfall
