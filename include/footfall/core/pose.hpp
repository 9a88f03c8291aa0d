#pragma once
// Pose helpers on Eigen::Isometry3d. Poses are named T_a_b: they map coordinates in frame b
// into frame a (DESIGN.md §3). Euler angles are intrinsic Z-Y-X (yaw, pitch, roll), i.e.
// R = Rz(yaw) * Ry(pitch) * Rx(roll).

#include <Eigen/Geometry>

namespace footfall {

struct XYZRPY {
  double x = 0, y = 0, z = 0;
  double roll = 0, pitch = 0, yaw = 0;
};

Eigen::Isometry3d poseFromXYZRPY(double x, double y, double z, double roll, double pitch, double yaw);
Eigen::Isometry3d poseFromXYZRPY(const XYZRPY& p);

/// Inverse of poseFromXYZRPY; pitch is returned in [-pi/2, pi/2], yaw and roll in (-pi, pi].
XYZRPY toXYZRPY(const Eigen::Isometry3d& T);

Eigen::Matrix3d rotationFromRPY(double roll, double pitch, double yaw);

/// Heading of the pose's x axis projected onto the world xy plane, in (-pi, pi]. Well defined
/// even at pitch = ±90 deg as long as the x axis is not vertical.
double yawOf(const Eigen::Isometry3d& T);
double yawOf(const Eigen::Matrix3d& R);

/// The same translation with the rotation reduced to its yaw (roll and pitch removed).
Eigen::Isometry3d yawOnly(const Eigen::Isometry3d& T);

/// Planar pose (x, y, yaw) at height z.
Eigen::Isometry3d poseFromXYYaw(double x, double y, double yaw, double z = 0.0);

/// Rotation angle (radians, [0, pi]) and translation distance between two poses.
double rotationDistance(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B);
double translationDistance(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B);

/// Re-orthonormalises the rotation part (accumulated numeric drift after many compositions).
Eigen::Isometry3d orthonormalized(const Eigen::Isometry3d& T);

}  // namespace footfall
