#pragma once
/// @file
/// The hierarchical, dynamically decoupling whole-body controller of SAM (Dietrich & Ott 2020, as
/// applied in the SAM field-of-view paper), eqs (5)-(22). Tasks, highest priority first:
///   1. tool-tip SE(3) impedance (6 rows, V1 = J1 qd, body twist of model.ee_frame),
///   2. base yaw (V2 = qd[0]),
///   3. elbow E1 damping (V3 = qd[3]).
/// Decoupled velocities nu_i = Jbar_i qd (nu_1 = V1; nu_2, nu_3 differ from V2, V3).
///
/// Real-time: step() is allocation-free, never throws and returns a ControlStatus. Everything
/// else (construction, setGains, diagnostics) is non-real-time.

#include "samfov/control/control_internal.hpp"
#include "samfov/control/control_status.hpp"
#include "samfov/control/controller_gains.hpp"
#include "samfov/control/disturbance_observer.hpp"
#include "samfov/control/robot_interface.hpp"
#include "samfov/control/task_references.hpp"
#include "samfov/model/robot_data.hpp"
#include "samfov/model/robot_model.hpp"

namespace samfov {

/// Rows of the stacked task coordinates: task 1 rows 0..5, task 2 row 6, task 3 row 7.
inline constexpr int kTask2Row = 6;
inline constexpr int kTask3Row = 7;

/// Scratch and results of the last step (read them for logs and tests). In admittance mode
/// "weighting" means M_a = blkdiag(M_adm, M_m), C_a = blkdiag(D_adm, C_m); in torque mode M, C.
struct HierarchicalWorkspace {
  RobotData data;  // the model's scratch: data.M, data.C, data.g of the controller's model

  MatrixN M_w = MatrixN::Identity();      // weighting inertia (M or M_a)
  MatrixN C_w = MatrixN::Zero();          // weighting Coriolis (C or C_a)
  MatrixN Mdot_w = MatrixN::Zero();       // d/dt M_w from Mdot = C + C^T (base row/col 0 for M_a)
  MatrixN M_w_inv = MatrixN::Identity();  // M_w^-1
  MatrixN M_w_inv_dot = MatrixN::Zero();  // -M_w^-1 Mdot_w M_w^-1

  Eigen::Isometry3d T_W_E = Eigen::Isometry3d::Identity();  // tool tip
  Vector6 V1 = Vector6::Zero();                             // tool-tip body twist
  Matrix6N J1 = Matrix6N::Zero();
  Matrix6N J1dot = Matrix6N::Zero();

  MatrixN J_aug = MatrixN::Zero();     // J_3^aug, (5)
  MatrixN Jbar = MatrixN::Zero();      // decoupled Jacobian, (8)-(9)
  MatrixN Jbar_dot = MatrixN::Zero();  // analytic d/dt Jbar
  MatrixN Jbar_inv = MatrixN::Zero();  // M_w^-1 Jbar^T blkdiag(Lambda_i)
  Eigen::Matrix<double, kDof, 6> J1_pinv = Eigen::Matrix<double, kDof, 6>::Zero();  // J1^{M+}
  VectorN Jbar2_pinv = VectorN::Zero();  // Jbar_2^{M+} (undamped, as in the projector N_3)
  MatrixN N2_T = MatrixN::Identity();    // N_2^T = I - J1^{M+} J1, (7)
  MatrixN N3_T = MatrixN::Identity();    // N_3^T = I - J2aug^{M+} J2aug
  MatrixN Lambda = MatrixN::Zero();  // blkdiag(Lambda_1, Lambda_2, Lambda_3) as used (maybe damped)
  MatrixN mu = MatrixN::Zero();      // (12)
  VectorN nu = VectorN::Zero();      // Jbar qd

  /// Normalised conditioning of J_3^aug in [0, 1] (see SafetyGains::rank_loss_threshold).
  double conditioning = 1.0;
  /// Relative damping added to each task inverse (0 when well conditioned).
  double damping[3] = {0.0, 0.0, 0.0};

  VectorN F_c = VectorN::Zero();           // stacked task forces F_c1 (6), F_c2, F_c3 (13)-(20)
  VectorN nu_d = VectorN::Zero();          // desired decoupled velocities used by the damping terms
  VectorN tau_gravity = VectorN::Zero();   // g (arm rows only in admittance mode)
  VectorN tau_task[3];                     // Jbar_i^T (F_ci + sum_{j != i} mu_ij nu_j), unscaled
  VectorN tau_mu = VectorN::Zero();        // (14), for logs
  VectorN tau_comp = VectorN::Zero();      // admittance mode: M_mb qdd_b,des + C_mb qd_b (measured)
  VectorN tau_observer = VectorN::Zero();  // -r, the disturbance observer's compensation
  VectorN tau = VectorN::Zero();           // final command torque (after saturation)
  /// Scale factors applied to the task torques by the priority saturation (1 = untouched).
  double task_scale[3] = {1.0, 1.0, 1.0};

  // Velocity-controlled base (21)
  double base_rate_des = 0.0;   // qd_b,des after this step (the yaw-rate reference sent)
  double base_accel_des = 0.0;  // qdd_b,des of this step
  double tau_base = 0.0;        // tau_b fed into the admittance

  HierarchicalWorkspace();
};

class HierarchicalController {
 public:
  /// `model` is the controller's own (possibly perturbed) model; it is copied. With a valid IMU
  /// (PlatformGains::use_imu) step() turns the copy's gravity_W into the tilted suspension frame.
  HierarchicalController(const RobotModel& model, const ControllerGains& gains, BaseMode mode,
                         double period_s = 1e-3);

  /// Non-real-time: replaces the gains.
  void setGains(const ControllerGains& gains);
  /// Resets the internal state (the admittance rate qd_b,des := measured qd[0]).
  void reset(const RobotState& state);

  /// One control period. Writes arm torques (and tau[0] = the yaw torque in torque mode, or the
  /// admittance input tau_b in velocity mode) and the yaw-rate reference. Never throws.
  ControlStatus step(const RobotState& state, const TaskReferences& references,
                     RobotCommand& command) noexcept;
  /// The safe command (gravity compensation plus joint damping; with a velocity base a zero
  /// yaw-rate reference and the admittance reset) for a loop that knows the state is faulty,
  /// e.g. a latched JointStateMonitor. Returns kSafeSensorFault. Never throws.
  ControlStatus safeStop(const RobotState& state, RobotCommand& command) noexcept;

  /// Only the decoupling quantities (M_w, Jbar, Jbar_dot, Jbar_inv, Lambda, mu, nu, projectors)
  /// at (q, qd); no task law, no state change. Returns kOk, kDampedNearSingular,
  /// kSafeRankLoss or kSafeNonFiniteInput. Allocation-free.
  ControlStatus computeDecoupling(const VectorN& q, const VectorN& qd) noexcept;

  const HierarchicalWorkspace& workspace() const { return ws_; }
  const RobotModel& model() const { return model_; }
  const ControllerGains& gains() const { return gains_; }
  BaseMode baseMode() const { return mode_; }
  double period() const { return period_s_; }
  /// Current admittance state qd_b,des (rad/s).
  double admittanceRate() const { return base_rate_des_; }
  /// The disturbance observer (ObserverGains); its estimate is what step() compensated.
  const MomentumObserver& observer() const { return observer_; }

  /// Diagnostic (non-real-time, no allocation): Lambda = Jbar^-T M_w Jbar^-1 computed with an LU
  /// of the last step's Jbar, and max|off-diagonal block entry| / max|entry|. Eq. (11) says 0.
  double lambdaOffDiagonalRatio() const;

 private:
  ControlStatus safeCommand(const RobotState& state, ControlStatus why,
                            RobotCommand& command) noexcept;

  RobotModel model_;
  ControllerGains gains_;
  BaseMode mode_;
  double period_s_;
  Eigen::Vector3d gravity_W_;  // the model's gravity in W (turned into S with the IMU)
  MomentumObserver observer_;
  control_internal::ImuTiltFilter imu_filter_;
  VectorN effort_limits_;
  VectorN last_gravity_ = VectorN::Zero();
  double base_rate_des_ = 0.0;
  HierarchicalWorkspace ws_;
};

}  // namespace samfov
