#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "footfall/core/angles.hpp"
#include "footfall/core/pose.hpp"

using namespace footfall;

TEST(Angles, WrapIntoHalfOpenRange) {
  EXPECT_DOUBLE_EQ(wrapAngle(0.0), 0.0);
  EXPECT_DOUBLE_EQ(wrapAngle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrapAngle(-kPi), kPi);  // (-pi, pi]: -pi maps to +pi
  EXPECT_NEAR(wrapAngle(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(wrapAngle(-3 * kPi / 2), kPi / 2, 1e-12);
  EXPECT_NEAR(wrapAngle(2 * kPi + 0.1), 0.1, 1e-12);
}

TEST(Angles, WrapIsExactForHugeAnglesAndRejectsNonFinite) {
  // 1e6 turns plus 0.3 rad: repeated subtraction would lose ~1e-9; remainder does not.
  const double big = 1e6 * 2 * kPi + 0.3;
  EXPECT_NEAR(wrapAngle(big), 0.3, 1e-8);
  EXPECT_TRUE(std::isnan(wrapAngle(std::numeric_limits<double>::infinity())));
  EXPECT_TRUE(std::isnan(wrapAngle(std::numeric_limits<double>::quiet_NaN())));
}

TEST(Angles, DifferenceTakesTheShortWay) {
  EXPECT_NEAR(angleDifference(degToRad(179), degToRad(-179)), degToRad(-2), 1e-12);
  EXPECT_NEAR(angleDifference(degToRad(-179), degToRad(179)), degToRad(2), 1e-12);
  EXPECT_NEAR(radToDeg(degToRad(37.5)), 37.5, 1e-12);
}

TEST(Pose, XYZRPYRoundTripOnRandomPoses) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> t(-5, 5), a(-kPi + 1e-3, kPi - 1e-3), p(-kPi / 2 + 1e-3, kPi / 2 - 1e-3);
  for (int i = 0; i < 500; ++i) {
    const XYZRPY in{t(rng), t(rng), t(rng), a(rng), p(rng), a(rng)};
    const Eigen::Isometry3d T = poseFromXYZRPY(in);
    const XYZRPY out = toXYZRPY(T);
    EXPECT_NEAR(out.x, in.x, 1e-12);
    EXPECT_NEAR(out.y, in.y, 1e-12);
    EXPECT_NEAR(out.z, in.z, 1e-12);
    EXPECT_NEAR(angleDifference(out.roll, in.roll), 0, 1e-9);
    EXPECT_NEAR(out.pitch, in.pitch, 1e-9);
    EXPECT_NEAR(angleDifference(out.yaw, in.yaw), 0, 1e-9);
    EXPECT_LT(rotationDistance(T, poseFromXYZRPY(out)), 1e-12);
  }
}

TEST(Pose, GimbalLockStillReproducesRotation) {
  const Eigen::Isometry3d T = poseFromXYZRPY(1, 2, 3, 0.4, kPi / 2, -0.7);
  const XYZRPY e = toXYZRPY(T);
  EXPECT_NEAR(e.pitch, kPi / 2, 1e-9);
  EXPECT_LT(rotationDistance(T, poseFromXYZRPY(e)), 1e-6);
}

TEST(Pose, ComposesAsIntrinsicZYX) {
  // A pure yaw of 90 deg maps the body x axis onto world y.
  const Eigen::Isometry3d T = poseFromXYZRPY(0, 0, 0, 0, 0, kPi / 2);
  EXPECT_TRUE((T.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  // Pitch is about the yawed y axis: nose-down pitch makes x point down in world.
  const Eigen::Isometry3d P = poseFromXYZRPY(0, 0, 0, 0, kPi / 2, 0);
  EXPECT_TRUE((P.linear() * Eigen::Vector3d::UnitX()).isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));
}

TEST(Pose, YawExtractionAndYawOnly) {
  const Eigen::Isometry3d T = poseFromXYZRPY(1, -2, 0.5, 0.2, -0.3, 2.5);
  EXPECT_NEAR(yawOf(T), 2.5, 1e-12);
  const Eigen::Isometry3d Y = yawOnly(T);
  EXPECT_TRUE(Y.translation().isApprox(T.translation()));
  const XYZRPY e = toXYZRPY(Y);
  EXPECT_NEAR(e.roll, 0, 1e-12);
  EXPECT_NEAR(e.pitch, 0, 1e-12);
  EXPECT_NEAR(e.yaw, 2.5, 1e-12);
  // Yaw 90 deg then pitch 90 deg: the x axis is vertical, the heading comes from the y axis.
  const Eigen::Isometry3d down = poseFromXYZRPY(0, 0, 0, 0, kPi / 2, kPi / 2);
  EXPECT_NEAR(yawOf(down), kPi / 2, 1e-9);
}

TEST(Pose, PlanarPoseAndInverseRoundTrip) {
  const Eigen::Isometry3d A = poseFromXYYaw(1.0, 2.0, 0.3, 0.15);
  EXPECT_NEAR(A.translation().z(), 0.15, 1e-15);
  const Eigen::Isometry3d B = poseFromXYZRPY(-1, 0.5, 2, 0.1, 0.2, 0.3);
  const Eigen::Isometry3d I = A * B * B.inverse() * A.inverse();
  EXPECT_LT(rotationDistance(I, Eigen::Isometry3d::Identity()), 1e-12);
  EXPECT_LT(translationDistance(I, Eigen::Isometry3d::Identity()), 1e-12);
}

TEST(Pose, OrthonormalizeRemovesDrift) {
  Eigen::Isometry3d T = poseFromXYZRPY(0, 0, 0, 0.1, 0.2, 0.3);
  T.linear() *= 1.001;
  T.linear()(0, 1) += 1e-3;
  const Eigen::Isometry3d R = orthonormalized(T);
  EXPECT_LT((R.linear() * R.linear().transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(R.linear().determinant(), 1.0, 1e-12);
  EXPECT_LT(rotationDistance(R, poseFromXYZRPY(0, 0, 0, 0.1, 0.2, 0.3)), 2e-3);
}
