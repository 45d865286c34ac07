#include "samfov/control/naive_controller.hpp"

#include <algorithm>
#include <cmath>

#include "samfov/control/control_internal.hpp"
#include "samfov/core/error.hpp"
#include "samfov/core/rotation.hpp"
#include "samfov/core/spatial.hpp"
#include "samfov/model/dynamics.hpp"
#include "samfov/model/kinematics.hpp"

namespace samfov {

NaiveController::NaiveController(const RobotModel& model, const ControllerGains& gains,
                                 BaseMode mode, double period_s)
    : model_(model), gains_(gains), mode_(mode), period_s_(period_s), gravity_W_(model.gravity_W) {
  validateControllerGains(gains_);
  if (!(std::isfinite(period_s_) && period_s_ > 0.0)) {
    throw Error("controller",
                "period_s: expected a finite number > 0, got " + std::to_string(period_s_));
  }
  effort_limits_ = model_.effortLimits() * gains_.safety.effort_scale;
  observer_.configure(gains_.observer, period_s_, mode_ == BaseMode::kTorque);
}

void NaiveController::setGains(const ControllerGains& gains) {
  validateControllerGains(gains);
  gains_ = gains;
  effort_limits_ = model_.effortLimits() * gains_.safety.effort_scale;
  observer_.configure(gains_.observer, period_s_, mode_ == BaseMode::kTorque);
}

ControlStatus NaiveController::safeStop(const RobotState& state, RobotCommand& command) noexcept {
  return safeCommand(state, ControlStatus::kSafeSensorFault, command);
}

ControlStatus NaiveController::safeCommand(const RobotState& state, ControlStatus why,
                                           RobotCommand& command) noexcept {
  VectorN tau =
      control_internal::safeTorque(model_, data_, state, gains_.safety.safe_damping, last_gravity_);
  if (mode_ == BaseMode::kVelocity) {
    tau[0] = 0.0;
    base_rate_des_ = 0.0;
  }
  control_internal::clipToLimits(effort_limits_, tau);
  tau_ = tau;
  command.tau = tau;
  command.base_yaw_rate_ref = 0.0;
  observer_.reset();
  return why;
}

void NaiveController::reset(const RobotState& state) {
  base_rate_des_ = std::isfinite(state.qd[0]) ? state.qd[0] : 0.0;
  observer_.reset();
  imu_filter_.reset();
}

ControlStatus NaiveController::step(const RobotState& state, const TaskReferences& references_W,
                                    RobotCommand& command) noexcept {
  const bool velocity_base = mode_ == BaseMode::kVelocity;
  const auto safe = [&](ControlStatus why) { return safeCommand(state, why, command); };
  if (!state.q.allFinite() || !state.qd.allFinite() ||
      !control_internal::referencesFinite(references_W)) {
    return safe(ControlStatus::kSafeNonFiniteInput);
  }
  // The same IMU handling as the hierarchical controller (PlatformGains).
  const control_internal::SuspensionFrameInputs inputs = control_internal::inputsInSuspensionFrame(
      gains_.platform, state, period_s_, imu_filter_, references_W, gravity_W_);
  const TaskReferences& references = inputs.references;
  model_.gravity_W = inputs.gravity;
  const VectorN& q = state.q;
  const VectorN& qd = state.qd;
  computeAllTerms(model_, data_, q, qd);  // M, C for the observer, g, kinematics
  const Eigen::Isometry3d T_W_E = framePose(model_, data_, model_.ee_frame);
  Matrix6N J1;
  frameBodyJacobian(model_, data_, model_.ee_frame, J1);
  const Vector6 V1 = J1 * qd;
  const VectorN g = data_.g;
  last_gravity_ = g;
  const VectorN tau_observer = -observer_.update(data_.M, data_.C, data_.g, qd, references.contact);

  // The same tool-tip impedance (18), without inertia shaping or feed-forward.
  const EeTaskGains& ee = gains_.ee;
  const Eigen::Matrix3d R_W_E = T_W_E.linear();
  const Eigen::Matrix3d R_W_Ed = references.T_W_Ed.linear();
  const Eigen::Matrix3d R_e = R_W_Ed.transpose() * R_W_E;
  const Eigen::Vector3d p_e =
      R_W_Ed.transpose() * (T_W_E.translation() - references.T_W_Ed.translation());
  const Eigen::Quaterniond quat_e =
      orientationError(Eigen::Quaterniond(R_W_Ed), Eigen::Quaterniond(R_W_E));
  const Eigen::Matrix3d E = quat_e.w() * Eigen::Matrix3d::Identity() - skew(quat_e.vec());
  const Vector6 V_ref = adjointLinearFirst(T_W_E.inverse() * references.T_W_Ed) * references.V_d;
  Vector6 F1;
  F1.head<3>() = -R_e.transpose() * ee.K_P.cwiseProduct(p_e);
  F1.tail<3>() = -2.0 * R_e.transpose() * E.transpose() * ee.K_O.cwiseProduct(quat_e.vec());
  F1 -= ee.K_D.asDiagonal() * (V1 - V_ref);

  // Joint-space yaw PD and elbow damping, added without any projection.
  VectorN tau_tasks[2];
  tau_tasks[0] = J1.transpose() * F1;
  tau_tasks[1].setZero();
  const double yaw_error = std::remainder(q[0] - references.yaw_d, 2.0 * 3.14159265358979323846);
  tau_tasks[1][0] = -gains_.yaw.K_O * yaw_error - gains_.yaw.K_D * (qd[0] - references.yaw_rate_d);
  tau_tasks[1][kElbowJoint] = -gains_.elbow.K_D * qd[kElbowJoint];

  VectorN fixed = g + tau_observer;
  if (velocity_base) fixed[0] = 0.0;
  double scales[2] = {1.0, 1.0};
  control_internal::priorityScales(fixed, tau_tasks, 2, effort_limits_, velocity_base ? 1 : 0,
                                   scales);
  VectorN tau = fixed + scales[0] * tau_tasks[0] + scales[1] * tau_tasks[1];
  if (velocity_base) {
    if (state.base_rate_saturated) base_rate_des_ = qd[0];
    const double tau_b = std::clamp(tau[0], -effort_limits_[0], effort_limits_[0]);
    tau[0] = tau_b;
    const AdmittanceGains& adm = gains_.admittance;
    // The same admittance (21) as the hierarchical controller.
    base_rate_des_ +=
        period_s_ * control_internal::admittanceAcceleration(adm, tau_b, qd[0], base_rate_des_);
    const double rate_limit = model_.bodies[0].limits.velocity;
    if (rate_limit > 0.0) base_rate_des_ = std::clamp(base_rate_des_, -rate_limit, rate_limit);
  }
  const bool clipped = control_internal::clipToLimits(effort_limits_, tau);
  if (!tau.allFinite() || !std::isfinite(base_rate_des_)) {
    return safe(ControlStatus::kSafeNonFiniteOutput);
  }
  tau_ = tau;
  command.tau = tau;
  command.base_yaw_rate_ref = velocity_base ? base_rate_des_ : 0.0;
  observer_.recordCommand(tau);
  if (clipped) return ControlStatus::kSaturatedClipped;
  if (scales[0] < 1.0 || scales[1] < 1.0) return ControlStatus::kSaturatedScaled;
  return ControlStatus::kOk;
}

}  // namespace samfov
