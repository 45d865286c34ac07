#pragma once
/// @file
/// Forward kinematics, frame Jacobians and their time derivatives. Allocation-free.

#include "samfov/model/robot_data.hpp"
#include "samfov/model/robot_model.hpp"

namespace samfov {

/// Poses of all bodies and their motion subspaces at q (velocities set to zero).
void forwardKinematics(const RobotModel& model, RobotData& data, const VectorN& q) noexcept;
/// Also the body velocities and Sdot, which the Jacobian derivative and C need.
void forwardKinematics(const RobotModel& model, RobotData& data, const VectorN& q,
                       const VectorN& qd) noexcept;

/// Pose T_W_frame of a frame after forwardKinematics.
Eigen::Isometry3d framePose(const RobotModel& model, const RobotData& data, int frame) noexcept;

/// Body Jacobian of a frame, linear rows first: V = [v; w] of the frame origin, in the frame's
/// axes (docs/architecture.md, Hierarchical controller: V1 = J1 qd). Needs forwardKinematics(q).
void frameBodyJacobian(const RobotModel& model, const RobotData& data, int frame,
                       Matrix6N& J) noexcept;

/// d/dt of frameBodyJacobian along qd. Needs forwardKinematics(q, qd).
void frameBodyJacobianDot(const RobotModel& model, const RobotData& data, int frame,
                          Matrix6N& Jdot) noexcept;

/// Body-frame pose error [p; theta-u] of T_W_target seen from T_W_current (linear first, like
/// frameBodyJacobian, so that J dq = error to first order).
Vector6 bodyPoseError(const Eigen::Isometry3d& T_W_current,
                      const Eigen::Isometry3d& T_W_target) noexcept;

/// Body twist [v; w] of a frame (linear first, frame axes). Needs forwardKinematics(q, qd).
Vector6 frameBodyTwist(const RobotModel& model, const RobotData& data, int frame) noexcept;

}  // namespace samfov
