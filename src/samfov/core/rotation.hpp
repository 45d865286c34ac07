#pragma once
/// @file
/// Rotation and pose helpers: quaternion errors, roll-pitch-yaw, theta-u, adjoints.

#include "samfov/core/types.hpp"

namespace samfov {

/// Quaternion `q` with its sign flipped, if needed, so that `reference.dot(q) >= 0` (the shorter
/// of the two equivalent rotations; docs/architecture.md, Conventions).
Eigen::Quaterniond alignedQuaternion(const Eigen::Quaterniond& q,
                                     const Eigen::Quaterniond& reference);

/// Orientation error quaternion of the current orientation relative to the desired one,
/// q_e = q_d^-1 q (so R_e = R_d^T R), with the sign chosen so that eta = q_e.w() >= 0.
Eigen::Quaterniond orientationError(const Eigen::Quaterniond& q_desired,
                                    const Eigen::Quaterniond& q_current);

/// Angle of a rotation, in [0, pi].
double rotationAngle(const Eigen::Matrix3d& R);

/// Rotation from URDF roll-pitch-yaw (fixed axes X, then Y, then Z): R = Rz(y) Ry(p) Rx(r).
Eigen::Matrix3d rotationFromRpy(double roll, double pitch, double yaw);
/// Inverse of rotationFromRpy.
Eigen::Vector3d rpyFromRotation(const Eigen::Matrix3d& R);

/// Rotation from a theta-u (axis times angle) vector, as ViSP and OpenCV's Rodrigues use.
Eigen::Matrix3d rotationFromThetaU(const Eigen::Vector3d& theta_u);
Eigen::Vector3d thetaUFromRotation(const Eigen::Matrix3d& R);

/// Adjoint of T_a_b acting on linear-first twists: V_a = Ad(T_a_b) V_b.
Matrix6 adjointLinearFirst(const Eigen::Isometry3d& T_a_b);

/// Pose from translation and rotation.
Eigen::Isometry3d makePose(const Eigen::Matrix3d& R, const Eigen::Vector3d& p);

}  // namespace samfov
