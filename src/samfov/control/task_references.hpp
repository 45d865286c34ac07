#pragma once
/// @file
/// References of the three tasks: the tool-tip trajectory (task 1), the base yaw (task 2) and
/// the elbow (task 3, pure damping). Set-points should reach the yaw task through
/// YawReferenceGenerator (setpoint_shaper.hpp), so a step is never an impulse.

#include "samfov/core/types.hpp"
#include "samfov/model/robot_data.hpp"
#include "samfov/model/robot_model.hpp"

namespace samfov {

struct TaskReferences {
  /// Desired tool-tip pose T_W_Ed (model.ee_frame).
  Eigen::Isometry3d T_W_Ed = Eigen::Isometry3d::Identity();
  /// Desired body twist of Ed, [v; w] linear first, in Ed's axes.
  Vector6 V_d = Vector6::Zero();
  /// Desired body acceleration d/dt V_d, linear first, in Ed's axes.
  Vector6 Vdot_d = Vector6::Zero();
  /// Base yaw reference q0_d (rad), its rate (rad/s) and acceleration (rad/s^2).
  double yaw_d = 0.0;
  double yaw_rate_d = 0.0;
  double yaw_accel_d = 0.0;
  /// The tool is (expected to be) in contact: the disturbance observer's estimate is frozen, so
  /// contact forces are not compensated away (ObserverGains).
  bool contact = false;
};

/// References that hold the current tool-tip pose and base yaw at rest (non-real-time helper;
/// runs forward kinematics in `data`).
TaskReferences holdCurrentReferences(const RobotModel& model, RobotData& data, const VectorN& q);

}  // namespace samfov
