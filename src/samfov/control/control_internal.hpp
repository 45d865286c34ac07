#pragma once
/// @file
/// Helpers shared by the controllers (not part of the public API): finiteness checks, the
/// priority saturation and the safe command. Allocation-free, never throw.

#include "samfov/control/controller_gains.hpp"
#include "samfov/control/robot_interface.hpp"
#include "samfov/control/task_references.hpp"
#include "samfov/model/robot_data.hpp"
#include "samfov/model/robot_model.hpp"

namespace samfov::control_internal {

bool referencesFinite(const TaskReferences& references);

/// Priority saturation. tau = fixed + sum_i s_i tau_task[i], i = 0 (highest) .. count-1. Finds the
/// largest scales, lowest priority first: s_{count-1} in [0, 1] is reduced until the limits hold;
/// if they cannot hold with it at 0, it stays 0 and the next higher task is scaled, and so on.
/// Rows below `first_row` are not checked (the velocity base's admittance input). Returns false
/// if even all-zero scales violate a limit (clipping is then needed).
bool priorityScales(const VectorN& fixed, const VectorN* tau_task, int count, const VectorN& limits,
                    int first_row, double* scales);
inline bool priorityScales(const VectorN& fixed, const VectorN (&tau_task)[3],
                           const VectorN& limits, int first_row, double (&scales)[3]) {
  return priorityScales(fixed, tau_task, 3, limits, first_row, scales);
}

/// The admittance (21), M_adm qdd_b,des + D_adm qd_b = tau_b, returning qdd_b,des. The damping
/// acts on the MEASURED base rate qd_b, not on the admittance state qd_b,des: the decoupling
/// evaluates the modified dynamics (22) at the measured qd, so its base row predicts exactly
/// this acceleration, and the arm's null-space motion (the arm rows of Jbar_2^T F_c2 and the
/// mu coupling) is computed for it. With D_adm on qd_b,des the two differ by
/// D_adm (qd_b,des - qd_b) / M_adm whenever the inner velocity loop lags (a first-order lag
/// of time constant T makes qd_b,des - qd_b ~ T qdd_b,des), and the tool tip sees the mismatch:
/// on the 0.15 m off-axis mount with SimParams' 200 Nms/rad loop this made the hierarchy worse
/// than the naive baseline (4.95e-5 m vs 2.89e-5 m); with the damping on qd_b it is 1.8e-6 m.
/// The admittance state then follows M_adm s^2 T + M_adm s + D_adm (stable for any T >= 0).
/// Price: a stalled base (qd_b = 0 while tau_b != 0) no longer bounds qd_b,des at tau_b / D_adm;
/// the inner loop's saturation (anti-windup resets qd_b,des to qd_b) and the base's URDF rate
/// limit (the clamp in step()) bound it instead.
/// With AdmittanceDamping::kCommandedRate it is the paper's (21) as written,
/// M_adm qdd_b,des + D_adm qd_b,des = tau_b: passive as an admittance and bounded
/// (|qd_b,des| <= |tau_b| / D_adm) on a stalled base, but the inner loop's lag reaches the tool.
inline double admittanceAcceleration(const AdmittanceGains& gains, double tau_b,
                                     double measured_rate, double commanded_rate) {
  const double rate =
      gains.damping_on == AdmittanceDamping::kMeasuredRate ? measured_rate : commanded_rate;
  return (tau_b - gains.damping * rate) / gains.inertia;
}

/// Complementary filter of the IMU's roll and pitch (PlatformGains::imu_filter_time_s).
class ImuTiltFilter {
 public:
  void reset() noexcept { initialized_ = false; }
  /// One period; returns the filtered IMU (rates passed through). Invalid input passes through.
  PlatformImu update(const PlatformImu& measured, double period_s, double time_constant_s) noexcept;

 private:
  bool initialized_ = false;
  double roll_ = 0.0, pitch_ = 0.0;
};

/// The platform's tilt (PlatformGains): T_W_S = rotation R_W_S = Rx(roll) Ry(pitch) about p_W_S.
Eigen::Isometry3d tiltTransform(const PlatformImu& imu, const Eigen::Vector3d& p_W_S) noexcept;

/// References given in W, expressed in the model's untilted suspension frame S (T_S_Ed =
/// T_W_S^-1 T_W_Ed), with the twist of a W-fixed frame seen from the rotating S added to V_d.
/// Returns the input unchanged without a valid IMU.
TaskReferences referencesInSuspensionFrame(const TaskReferences& in_W, const PlatformImu& imu,
                                           const Eigen::Vector3d& p_W_S) noexcept;

/// The references and gravity a controller's step uses (PlatformGains): with use_imu and a
/// valid IMU, the filtered tilt (one filter period) carries the W references and gravity into
/// the model's untilted suspension frame S; otherwise both pass unchanged. Shared by both
/// controllers, so the naive baseline gets the same tilt handling.
struct SuspensionFrameInputs {
  TaskReferences references;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
};
SuspensionFrameInputs inputsInSuspensionFrame(const PlatformGains& gains, const RobotState& state,
                                              double period_s, ImuTiltFilter& filter,
                                              const TaskReferences& references_W,
                                              const Eigen::Vector3d& gravity_W) noexcept;

/// Clips joint by joint to [-limits, limits]; returns true if any joint was clipped.
bool clipToLimits(const VectorN& limits, VectorN& tau);

/// Gravity compensation plus joint damping, g(q) - D qd. A non-finite q falls back to
/// `last_gravity`; non-finite qd entries contribute no damping.
VectorN safeTorque(const RobotModel& model, RobotData& data, const RobotState& state,
                   const VectorN& damping, const VectorN& last_gravity);

}  // namespace samfov::control_internal
