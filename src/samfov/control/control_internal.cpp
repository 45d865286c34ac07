#include "samfov/control/control_internal.hpp"

#include <algorithm>
#include <cmath>

#include "samfov/model/dynamics.hpp"
#include "samfov/model/platform_tilt.hpp"

namespace samfov::control_internal {

bool referencesFinite(const TaskReferences& r) {
  return r.T_W_Ed.matrix().allFinite() && r.V_d.allFinite() && r.Vdot_d.allFinite() &&
         std::isfinite(r.yaw_d) && std::isfinite(r.yaw_rate_d) && std::isfinite(r.yaw_accel_d);
}

namespace {

// Largest s in [0, 1] with |base + s d| <= limit on the checked rows; -1 if base itself violates.
double largestFeasibleScale(const VectorN& base, const VectorN& d, const VectorN& limits,
                            int first_row) {
  double s = 1.0;
  for (int j = first_row; j < kDof; ++j) {
    const double L = limits[j];
    if (std::abs(base[j]) > L) return -1.0;
    if (d[j] > 0.0) {
      s = std::min(s, (L - base[j]) / d[j]);
    } else if (d[j] < 0.0) {
      s = std::min(s, (L + base[j]) / -d[j]);
    }
  }
  return std::max(s, 0.0);
}

}  // namespace

bool priorityScales(const VectorN& fixed, const VectorN* tau_task, int count, const VectorN& limits,
                    int first_row, double* scales) {
  // Try, from the lowest priority up, keeping all higher tasks at full scale.
  for (int k = count - 1; k >= 0; --k) {
    VectorN base = fixed;
    for (int i = 0; i < k; ++i) base += tau_task[i];
    const double s = largestFeasibleScale(base, tau_task[k], limits, first_row);
    if (s >= 0.0) {
      for (int i = 0; i < k; ++i) scales[i] = 1.0;
      scales[k] = s;
      for (int i = k + 1; i < count; ++i) scales[i] = 0.0;
      return true;
    }
  }
  for (int i = 0; i < count; ++i) scales[i] = 0.0;
  return false;
}

bool clipToLimits(const VectorN& limits, VectorN& tau) {
  bool clipped = false;
  for (int j = 0; j < kDof; ++j) {
    if (std::abs(tau[j]) > limits[j]) {
      tau[j] = std::clamp(tau[j], -limits[j], limits[j]);
      clipped = true;
    }
  }
  return clipped;
}

VectorN safeTorque(const RobotModel& model, RobotData& data, const RobotState& state,
                   const VectorN& damping, const VectorN& last_gravity) {
  VectorN tau = last_gravity;
  if (state.q.allFinite()) tau = computeGravity(model, data, state.q);
  if (!tau.allFinite()) tau.setZero();
  for (int j = 0; j < kDof; ++j) {
    if (std::isfinite(state.qd[j])) tau[j] -= damping[j] * state.qd[j];
  }
  return tau;
}

PlatformImu ImuTiltFilter::update(const PlatformImu& measured, double period_s,
                                  double time_constant_s) noexcept {
  if (!measured.valid || !std::isfinite(measured.roll) || !std::isfinite(measured.pitch) ||
      !std::isfinite(measured.roll_rate) || !std::isfinite(measured.pitch_rate)) {
    // A missing or non-finite reading: no tilt compensation this period (the model's
    // untilted frame), rather than a NaN that would drop the command to the safe fallback.
    initialized_ = false;
    PlatformImu none = measured;
    none.valid = false;
    return none;
  }
  if (!initialized_ || !(time_constant_s > 0.0)) {
    roll_ = measured.roll;
    pitch_ = measured.pitch;
    initialized_ = true;
  } else {
    const double alpha = time_constant_s / (time_constant_s + period_s);
    roll_ = alpha * (roll_ + period_s * measured.roll_rate) + (1.0 - alpha) * measured.roll;
    pitch_ = alpha * (pitch_ + period_s * measured.pitch_rate) + (1.0 - alpha) * measured.pitch;
  }
  PlatformImu out = measured;
  out.roll = roll_;
  out.pitch = pitch_;
  return out;
}

Eigen::Isometry3d tiltTransform(const PlatformImu& imu, const Eigen::Vector3d& p_W_S) noexcept {
  return platformTiltTransform(imu.roll, imu.pitch, p_W_S);
}

SuspensionFrameInputs inputsInSuspensionFrame(const PlatformGains& gains, const RobotState& state,
                                              double period_s, ImuTiltFilter& filter,
                                              const TaskReferences& references_W,
                                              const Eigen::Vector3d& gravity_W) noexcept {
  SuspensionFrameInputs out;
  const PlatformImu imu = gains.use_imu && state.imu.valid
                              ? filter.update(state.imu, period_s, gains.imu_filter_time_s)
                              : PlatformImu{};
  if (!imu.valid) {  // no IMU, or a non-finite reading (ImuTiltFilter::update)
    out.references = references_W;
    out.gravity = gravity_W;
    return out;
  }
  out.references = referencesInSuspensionFrame(references_W, imu, gains.p_W_S);
  out.gravity = tiltTransform(imu, gains.p_W_S).linear().transpose() * gravity_W;
  return out;
}

TaskReferences referencesInSuspensionFrame(const TaskReferences& in_W, const PlatformImu& imu,
                                           const Eigen::Vector3d& p_W_S) noexcept {
  if (!imu.valid) return in_W;
  TaskReferences out = in_W;
  const Eigen::Isometry3d T_W_S = tiltTransform(imu, p_W_S);
  out.T_W_Ed = T_W_S.inverse() * in_W.T_W_Ed;
  // Angular velocity of S in W for R = Rx(roll) Ry(pitch): roll_rate x + pitch_rate Rx y; in S.
  const Eigen::Vector3d w_W =
      imu.roll_rate * Eigen::Vector3d::UnitX() +
      imu.pitch_rate *
          (Eigen::AngleAxisd(imu.roll, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitY());
  const Eigen::Vector3d w_S = T_W_S.linear().transpose() * w_W;
  // A W-fixed point moves in S with -w_S x (p - p_S); its frame turns with -w_S.
  const Eigen::Matrix3d R_S_Ed = out.T_W_Ed.linear();
  const Eigen::Vector3d r_S = out.T_W_Ed.translation() - p_W_S;
  out.V_d.head<3>() += R_S_Ed.transpose() * (-w_S.cross(r_S));
  out.V_d.tail<3>() += R_S_Ed.transpose() * (-w_S);
  return out;
}

}  // namespace samfov::control_internal
