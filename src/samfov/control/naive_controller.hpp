#pragma once
/// @file
/// A deliberately naive baseline: the same tool-tip impedance (18), plus a joint-space PD on the
/// base yaw and damping on E1, simply summed, with no null-space projection and no decoupling:
///   tau = g + J1^T F_c1 + e_0 (-K_O,yaw (q0 - yaw_d) - K_D,yaw (qd0 - yaw_rate_d)) - e_3 K_D3 qd3.
/// It exists to show why the hierarchy is needed (the yaw PD pushes the end effector).
/// With a velocity-controlled base, tau[0] drives the same admittance (21), without tau_comp.
/// It gets the same model-error compensation (the disturbance observer) and the same IMU
/// handling as the hierarchical controller, so the comparison stays fair.

#include "samfov/control/control_internal.hpp"
#include "samfov/control/control_status.hpp"
#include "samfov/control/controller_gains.hpp"
#include "samfov/control/disturbance_observer.hpp"
#include "samfov/control/robot_interface.hpp"
#include "samfov/control/task_references.hpp"
#include "samfov/model/robot_data.hpp"
#include "samfov/model/robot_model.hpp"

namespace samfov {

class NaiveController {
 public:
  NaiveController(const RobotModel& model, const ControllerGains& gains, BaseMode mode,
                  double period_s = 1e-3);
  void setGains(const ControllerGains& gains);
  void reset(const RobotState& state);
  /// Allocation-free, never throws. Same safety rules as HierarchicalController (non-finite
  /// guard, saturation by scaling the yaw/elbow part first, clipping last).
  ControlStatus step(const RobotState& state, const TaskReferences& references,
                     RobotCommand& command) noexcept;
  /// The safe command (gravity compensation plus joint damping; with a velocity base a zero
  /// yaw-rate reference and the admittance reset) for a loop that knows the state is faulty,
  /// e.g. a latched JointStateMonitor. Returns kSafeSensorFault. Never throws.
  ControlStatus safeStop(const RobotState& state, RobotCommand& command) noexcept;

  const RobotModel& model() const { return model_; }
  BaseMode baseMode() const { return mode_; }
  double admittanceRate() const { return base_rate_des_; }
  /// The last command torque.
  const VectorN& lastTorque() const { return tau_; }
  const MomentumObserver& observer() const { return observer_; }

 private:
  ControlStatus safeCommand(const RobotState& state, ControlStatus why,
                            RobotCommand& command) noexcept;

  RobotModel model_;
  ControllerGains gains_;
  BaseMode mode_;
  double period_s_;
  Eigen::Vector3d gravity_W_;
  MomentumObserver observer_;
  control_internal::ImuTiltFilter imu_filter_;
  VectorN effort_limits_;
  VectorN last_gravity_ = VectorN::Zero();
  VectorN tau_ = VectorN::Zero();
  double base_rate_des_ = 0.0;
  RobotData data_;
};

}  // namespace samfov
