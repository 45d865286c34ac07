#pragma once
/// @file
/// The suspended platform's tilt as a rigid motion of the whole robot in W.

#include <Eigen/Geometry>

namespace samfov {

/// T_W_S: the rotation R = Rx(roll) Ry(pitch) about the suspension point p_W_S (the platform
/// swings on its cables about it). A point p of the untilted robot is at T_W_S p.
Eigen::Isometry3d platformTiltTransform(double roll, double pitch,
                                        const Eigen::Vector3d& p_W_S) noexcept;

}  // namespace samfov
