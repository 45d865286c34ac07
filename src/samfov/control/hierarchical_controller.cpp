#include "samfov/control/hierarchical_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "samfov/control/control_internal.hpp"
#include "samfov/core/error.hpp"
#include "samfov/core/rotation.hpp"
#include "samfov/core/spatial.hpp"
#include "samfov/model/dynamics.hpp"
#include "samfov/model/kinematics.hpp"

namespace samfov {

using Matrix86 = Eigen::Matrix<double, kDof, 6>;
using RowVectorN = Eigen::Matrix<double, 1, kDof>;

namespace {

constexpr double kPi = 3.14159265358979323846;
// Length that makes the tool tip's linear Jacobian rows comparable to its angular ones (about
// half the LWR's reach), m.
constexpr double kCharacteristicLength = 0.5;

// Relative damping of a task inverse from its conditioning (0 when well conditioned, rising
// smoothly to damping_max at zero conditioning).
inline double dampingFor(double conditioning, const SafetyGains& safety) {
  if (!(conditioning < safety.damping_threshold)) return 0.0;
  const double x = 1.0 - std::max(conditioning, 0.0) / safety.damping_threshold;
  return safety.damping_max * x * x;
}

// Lie bracket ad_V W of linear-first twists V = [v; w]: [w x v_W + v x w_W; w x w_W].
inline Vector6 adjointBracket(const Vector6& V, const Vector6& W) {
  Vector6 out;
  out.head<3>() = V.tail<3>().cross(W.head<3>()) + V.head<3>().cross(W.tail<3>());
  out.tail<3>() = V.tail<3>().cross(W.tail<3>());
  return out;
}

}  // namespace

HierarchicalWorkspace::HierarchicalWorkspace() {
  for (auto& t : tau_task) t.setZero();
}

HierarchicalController::HierarchicalController(const RobotModel& model,
                                               const ControllerGains& gains, BaseMode mode,
                                               double period_s)
    : model_(model), gains_(gains), mode_(mode), period_s_(period_s), gravity_W_(model.gravity_W) {
  validateControllerGains(gains_);
  if (!(std::isfinite(period_s_) && period_s_ > 0.0)) {
    throw Error("controller",
                "period_s: expected a finite number > 0, got " + std::to_string(period_s_));
  }
  effort_limits_ = model_.effortLimits() * gains_.safety.effort_scale;
  observer_.configure(gains_.observer, period_s_, mode_ == BaseMode::kTorque);
}

void HierarchicalController::setGains(const ControllerGains& gains) {
  validateControllerGains(gains);
  gains_ = gains;
  effort_limits_ = model_.effortLimits() * gains_.safety.effort_scale;
  observer_.configure(gains_.observer, period_s_, mode_ == BaseMode::kTorque);
}

ControlStatus HierarchicalController::safeStop(const RobotState& state,
                                               RobotCommand& command) noexcept {
  return safeCommand(state, ControlStatus::kSafeSensorFault, command);
}

void HierarchicalController::reset(const RobotState& state) {
  base_rate_des_ = std::isfinite(state.qd[0]) ? state.qd[0] : 0.0;
  ws_.base_rate_des = base_rate_des_;
  ws_.base_accel_des = 0.0;
  observer_.reset();
  imu_filter_.reset();
}

ControlStatus HierarchicalController::computeDecoupling(const VectorN& q,
                                                        const VectorN& qd) noexcept {
  HierarchicalWorkspace& w = ws_;
  if (!q.allFinite() || !qd.allFinite()) return ControlStatus::kSafeNonFiniteInput;

  computeAllTerms(model_, w.data, q, qd);  // M, C, g and the kinematics with velocities
  const int ee = model_.ee_frame;
  w.T_W_E = framePose(model_, w.data, ee);
  frameBodyJacobian(model_, w.data, ee, w.J1);
  frameBodyJacobianDot(model_, w.data, ee, w.J1dot);
  w.V1.noalias() = w.J1 * qd;

  // Weighting: M, C (torque base) or M_a, C_a (velocity base, paper III-C). Mdot = C + C^T.
  w.M_w = w.data.M;
  w.C_w = w.data.C;
  w.Mdot_w = w.data.C + w.data.C.transpose();
  if (mode_ == BaseMode::kVelocity) {
    w.M_w.row(0).setZero();
    w.M_w.col(0).setZero();
    w.C_w.row(0).setZero();
    w.C_w.col(0).setZero();
    w.Mdot_w.row(0).setZero();
    w.Mdot_w.col(0).setZero();
    w.M_w(0, 0) = gains_.admittance.inertia;
    w.C_w(0, 0) = gains_.admittance.damping;
  }
  const Eigen::LLT<MatrixN> llt_M(w.M_w);
  if (llt_M.info() != Eigen::Success) return ControlStatus::kSafeRankLoss;
  w.M_w_inv = llt_M.solve(MatrixN::Identity());
  const MatrixN Mdot_Minv = w.Mdot_w.lazyProduct(w.M_w_inv);
  w.M_w_inv_dot.noalias() = -w.M_w_inv.lazyProduct(Mdot_Minv);
  const MatrixN& Minv = w.M_w_inv;
  const MatrixN& Minv_dot = w.M_w_inv_dot;

  // ---- Task 1: Jbar_1 = J1 (N_1 = I). Projector P1 = J1^{M+} J1, undamped.
  const Matrix86 Y1 = Minv.lazyProduct(w.J1.transpose());  // M^-1 J1^T
  const Matrix6 X1 = w.J1.lazyProduct(Y1);                 // Lambda_1^-1
  const Eigen::LLT<Matrix6> llt_X1(X1);
  // Conditioning of task 1: the smallest Cholesky pivot of X1 relative to its largest diagonal
  // entry, with the linear rows made unitless by a characteristic length (a vanishing Jacobian
  // row, as near the straight-hanging arm, must show; a per-row normalisation would hide it).
  double cond1 = 0.0;
  if (llt_X1.info() == Eigen::Success) {
    const Matrix6 L = llt_X1.matrixL();
    double largest = 0.0, smallest = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 6; ++k) {
      const double row_scale = k < 3 ? 1.0 / (kCharacteristicLength * kCharacteristicLength) : 1.0;
      largest = std::max(largest, X1(k, k) * row_scale);
      smallest = std::min(smallest, L(k, k) * L(k, k) * row_scale);
    }
    cond1 = largest > 0.0 ? smallest / largest : 0.0;
    if (!std::isfinite(cond1)) cond1 = 0.0;
  }
  if (cond1 < gains_.safety.rank_loss_threshold) {
    w.conditioning = cond1;
    return ControlStatus::kSafeRankLoss;
  }
  const Matrix6 Lambda1 = llt_X1.solve(Matrix6::Identity());
  Matrix86 Y1_dot = Minv_dot.lazyProduct(w.J1.transpose());
  Y1_dot.noalias() += Minv.lazyProduct(w.J1dot.transpose());
  Matrix6 X1_dot = w.J1dot.lazyProduct(Y1);
  X1_dot.noalias() += w.J1.lazyProduct(Y1_dot);
  const Matrix6 Lambda1_dot = -Lambda1 * X1_dot * Lambda1;
  w.J1_pinv.noalias() = Y1 * Lambda1;  // J1^{M+}
  MatrixN P = w.J1_pinv.lazyProduct(w.J1);
  const Matrix86 Y1_pinv_dot = Y1_dot * Lambda1 + Y1 * Lambda1_dot;
  MatrixN P_dot = Y1_pinv_dot.lazyProduct(w.J1);
  P_dot.noalias() += w.J1_pinv.lazyProduct(w.J1dot);
  w.N2_T = MatrixN::Identity() - P;

  // ---- Task 2: J2 = e_0^T, Jbar_2 = e_0^T N_2^T, Jbardot_2 = -e_0^T Pdot.
  RowVectorN Jbar2 = w.N2_T.row(0);
  RowVectorN Jbar2_dot = -P_dot.row(0);
  const VectorN Y2 = Minv * Jbar2.transpose();
  const double X2 = Jbar2.dot(Y2.transpose());
  const double cond2 = X2 / Minv(0, 0);
  if (!(cond2 >= gains_.safety.rank_loss_threshold)) {
    w.conditioning = std::min(cond1, std::isfinite(cond2) ? cond2 : 0.0);
    return ControlStatus::kSafeRankLoss;
  }
  const double Lambda2 = 1.0 / X2;
  const VectorN Y2_dot = Minv_dot * Jbar2.transpose() + Minv * Jbar2_dot.transpose();
  const double X2_dot = Jbar2_dot.dot(Y2.transpose()) + Jbar2.dot(Y2_dot.transpose());
  const double Lambda2_dot = -Lambda2 * X2_dot * Lambda2;
  w.Jbar2_pinv = Y2 * Lambda2;  // Jbar_2^{M+}
  P.noalias() += w.Jbar2_pinv * Jbar2;
  P_dot.noalias() +=
      Y2_dot * (Lambda2 * Jbar2) + Y2 * (Lambda2_dot * Jbar2) + w.Jbar2_pinv * Jbar2_dot;
  w.N3_T = MatrixN::Identity() - P;

  // ---- Task 3: J3 = e_3^T.
  const RowVectorN Jbar3 = w.N3_T.row(kElbowJoint);
  const RowVectorN Jbar3_dot = -P_dot.row(kElbowJoint);
  const VectorN Y3 = Minv * Jbar3.transpose();
  const double X3 = Jbar3.dot(Y3.transpose());
  const double cond3 = X3 / Minv(kElbowJoint, kElbowJoint);
  w.conditioning = std::min({cond1, cond2, std::isfinite(cond3) ? cond3 : 0.0});
  if (!(w.conditioning >= gains_.safety.rank_loss_threshold)) return ControlStatus::kSafeRankLoss;

  // ---- Stacks (5), (9) and the task inverses (damped only near singularities).
  w.J_aug.setZero();
  w.J_aug.topRows<6>() = w.J1;
  w.J_aug(kTask2Row, 0) = 1.0;
  w.J_aug(kTask3Row, kElbowJoint) = 1.0;
  w.Jbar.topRows<6>() = w.J1;
  w.Jbar.row(kTask2Row) = Jbar2;
  w.Jbar.row(kTask3Row) = Jbar3;
  w.Jbar_dot.topRows<6>() = w.J1dot;
  w.Jbar_dot.row(kTask2Row) = Jbar2_dot;
  w.Jbar_dot.row(kTask3Row) = Jbar3_dot;

  w.damping[0] = dampingFor(cond1, gains_.safety);
  w.damping[1] = dampingFor(cond2, gains_.safety);
  w.damping[2] = dampingFor(cond3, gains_.safety);
  w.Lambda.setZero();
  if (w.damping[0] > 0.0) {
    Matrix6 X1_damped = X1;
    X1_damped.diagonal() *= 1.0 + w.damping[0];
    w.Lambda.topLeftCorner<6, 6>() = X1_damped.llt().solve(Matrix6::Identity());
  } else {
    w.Lambda.topLeftCorner<6, 6>() = Lambda1;
  }
  w.Lambda(kTask2Row, kTask2Row) = 1.0 / (X2 + w.damping[1] * Minv(0, 0));
  w.Lambda(kTask3Row, kTask3Row) = 1.0 / (X3 + w.damping[2] * Minv(kElbowJoint, kElbowJoint));

  // Jbar^-1 = M^-1 Jbar^T blkdiag(Lambda_i) (an identity of the decoupling, (11)).
  w.Jbar_inv.leftCols<6>() = Y1 * w.Lambda.topLeftCorner<6, 6>();
  w.Jbar_inv.col(kTask2Row) = Y2 * w.Lambda(kTask2Row, kTask2Row);
  w.Jbar_inv.col(kTask3Row) = Y3 * w.Lambda(kTask3Row, kTask3Row);

  // mu = Jbar^-T (C - M Jbar^-1 Jbardot) Jbar^-1 (12).
  MatrixN inner = w.C_w;
  const MatrixN JbarInv_JbarDot = w.Jbar_inv.lazyProduct(w.Jbar_dot);
  inner.noalias() -= w.M_w.lazyProduct(JbarInv_JbarDot);
  const MatrixN inner_JbarInv = inner.lazyProduct(w.Jbar_inv);
  w.mu.noalias() = w.Jbar_inv.transpose().lazyProduct(inner_JbarInv);
  w.nu.noalias() = w.Jbar * qd;

  const bool damped = w.damping[0] > 0.0 || w.damping[1] > 0.0 || w.damping[2] > 0.0;
  return damped ? ControlStatus::kDampedNearSingular : ControlStatus::kOk;
}

ControlStatus HierarchicalController::step(const RobotState& state,
                                           const TaskReferences& references_W,
                                           RobotCommand& command) noexcept {
  HierarchicalWorkspace& w = ws_;
  if (!control_internal::referencesFinite(references_W) || !std::isfinite(state.time_s)) {
    return safeCommand(state, ControlStatus::kSafeNonFiniteInput, command);
  }
  // The model lives in the suspension frame S; with the IMU, the references and gravity are
  // turned into it (PlatformGains).
  const control_internal::SuspensionFrameInputs inputs = control_internal::inputsInSuspensionFrame(
      gains_.platform, state, period_s_, imu_filter_, references_W, gravity_W_);
  const TaskReferences& references = inputs.references;
  model_.gravity_W = inputs.gravity;
  const ControlStatus decoupling = computeDecoupling(state.q, state.qd);
  if (isSafeFallback(decoupling)) return safeCommand(state, decoupling, command);
  w.tau_observer = -observer_.update(w.data.M, w.data.C, w.data.g, state.qd, references.contact);
  const VectorN& q = state.q;
  const VectorN& qd = state.qd;
  const bool velocity_base = mode_ == BaseMode::kVelocity;

  // ---- Task 1 (18) with tracking feed-forward (Dietrich & Ott 2020).
  const EeTaskGains& ee = gains_.ee;
  const Eigen::Matrix3d R_W_E = w.T_W_E.linear();
  const Eigen::Matrix3d R_W_Ed = references.T_W_Ed.linear();
  const Eigen::Matrix3d R_e = R_W_Ed.transpose() * R_W_E;  // R_Ed_E
  const Eigen::Vector3d p_e =
      R_W_Ed.transpose() * (w.T_W_E.translation() - references.T_W_Ed.translation());  // in Ed
  const Eigen::Quaterniond quat_e =
      orientationError(Eigen::Quaterniond(R_W_Ed), Eigen::Quaterniond(R_W_E));
  const double eta = quat_e.w();
  const Eigen::Vector3d eps = quat_e.vec();
  const Eigen::Matrix3d E = eta * Eigen::Matrix3d::Identity() - skew(eps);
  const Eigen::Isometry3d T_E_Ed = w.T_W_E.inverse() * references.T_W_Ed;
  const Matrix6 Ad_E_Ed = adjointLinearFirst(T_E_Ed);
  const Vector6 V_ref = Ad_E_Ed * references.V_d;  // desired twist carried into E
  const Vector6 Vdot_ref = Ad_E_Ed * references.Vdot_d - adjointBracket(w.V1, V_ref);
  Vector6 F1;
  F1.head<3>() = -R_e.transpose() * ee.K_P.cwiseProduct(p_e);
  F1.tail<3>() = -2.0 * R_e.transpose() * E.transpose() * ee.K_O.cwiseProduct(eps);
  F1.noalias() -= ee.K_D.asDiagonal() * (w.V1 - V_ref);
  const Matrix6 Lambda1 = w.Lambda.topLeftCorner<6, 6>();
  const Matrix6 mu11 = w.mu.topLeftCorner<6, 6>();
  if (ee.feedforward) F1.noalias() += Lambda1 * Vdot_ref + mu11 * V_ref;

  // Desired decoupled velocities nu_d = Jbar qd_d, where qd_d is the kinetic-energy-minimal
  // joint velocity with V1 = V_ref, V2 = yaw_rate_d, V3 = 0 (built recursively with the
  // undamped projectors): nu_d1 = V_ref, nu_d2 = yaw_rate_d - e0^T qd_d1, nu_d3 = -e3^T qd_d2.
  const VectorN qd_des1 = w.J1_pinv * V_ref;
  const double nu_d2 = references.yaw_rate_d - qd_des1[0];
  const VectorN qd_des2 = qd_des1 + w.Jbar2_pinv * nu_d2;
  const double nu_d3 = -qd_des2[kElbowJoint];
  w.nu_d.head<6>() = V_ref;
  w.nu_d[kTask2Row] = nu_d2;
  w.nu_d[kTask3Row] = nu_d3;

  // ---- Task 2 (19): F_c2 = -2 S R_e2^T E^T K_Ob eps_e2 - K_Db (nu_2 - nu_2,d). For a rotation
  // about the yaw axis this is -K_Ob sin(yaw - yaw_d).
  const YawTaskGains& yaw = gains_.yaw;
  const double yaw_error = std::remainder(q[0] - references.yaw_d, 2.0 * kPi);
  const double eps2 = std::sin(0.5 * yaw_error);
  const double eta2 = std::cos(0.5 * yaw_error);
  double F2 = -2.0 * yaw.K_O * eta2 * eps2 - yaw.K_D * (w.nu[kTask2Row] - nu_d2);
  if (yaw.feedforward) {
    F2 += w.Lambda(kTask2Row, kTask2Row) * references.yaw_accel_d +
          w.mu(kTask2Row, kTask2Row) * nu_d2;
  }

  // ---- Task 3 (20): elbow damping plus the joint-limit margin spring.
  const ElbowTaskGains& elbow = gains_.elbow;
  double F3 = -elbow.K_D * (w.nu[kTask3Row] - nu_d3);
  {
    const Body& e1 = model_.bodies[kElbowJoint];
    const double upper = e1.limits.upper - elbow.limit_margin_rad;
    const double lower = e1.limits.lower + elbow.limit_margin_rad;
    const double qe = q[kElbowJoint];
    if (qe > upper) F3 -= elbow.limit_stiffness * (qe - upper);
    if (qe < lower) F3 -= elbow.limit_stiffness * (qe - lower);
  }
  w.F_c.head<6>() = F1;
  w.F_c[kTask2Row] = F2;
  w.F_c[kTask3Row] = F3;

  // ---- Cross-coupling compensation (14) split by task: row block i of (mu - blkdiag mu_ii) nu.
  VectorN coupling = w.mu * w.nu;
  coupling.head<6>().noalias() -= mu11 * w.nu.head<6>();
  coupling[kTask2Row] -= w.mu(kTask2Row, kTask2Row) * w.nu[kTask2Row];
  coupling[kTask3Row] -= w.mu(kTask3Row, kTask3Row) * w.nu[kTask3Row];
  w.tau_mu.noalias() = w.Jbar.transpose() * coupling;
  const VectorN F_total = w.F_c + coupling;
  w.tau_task[0].noalias() = w.J1.transpose() * F_total.head<6>();
  w.tau_task[1] = w.Jbar.row(kTask2Row).transpose() * F_total[kTask2Row];
  w.tau_task[2] = w.Jbar.row(kTask3Row).transpose() * F_total[kTask3Row];

  // ---- Gravity; in admittance mode only the arm rows (22).
  w.tau_gravity = w.data.g;
  if (velocity_base) w.tau_gravity[0] = 0.0;
  last_gravity_ = w.data.g;

  // ---- Velocity base: admittance (21), anti-windup and tau_comp on the arm rows (22). Both
  // use the measured base rate, the velocity at which (22) and the decoupling are evaluated
  // (see control_internal::admittanceAcceleration): tau_comp cancels the true arm-row coupling
  // M_mb qdd_b,des + C_mb qd_b, so the arm rows follow M_m qdd_m + C_m qd_m = tau_m exactly when
  // the base accelerates at qdd_b,des.
  const AdmittanceGains& adm = gains_.admittance;
  const double measured_rate = qd[0];
  const auto baseAccel = [&](double tau_b) {
    return control_internal::admittanceAcceleration(adm, tau_b, measured_rate, base_rate_des_);
  };
  const auto compensation = [&](double accel_des) {
    VectorN comp = w.data.M.col(0) * accel_des + w.data.C.col(0) * measured_rate;
    comp[0] = 0.0;
    return comp;
  };
  VectorN tau_fixed = w.tau_gravity + w.tau_observer;
  if (velocity_base) {
    if (state.base_rate_saturated) base_rate_des_ = qd[0];  // anti-windup
    // First estimate with the unscaled task torques; refined after the saturation below.
    const double tau_b = w.tau_task[0][0] + w.tau_task[1][0] + w.tau_task[2][0];
    tau_fixed += compensation(baseAccel(tau_b));
  }

  // ---- Priority saturation: scale task 3, then 2, then 1; clip joint by joint last.
  control_internal::priorityScales(tau_fixed, w.tau_task, effort_limits_, velocity_base ? 1 : 0,
                                   w.task_scale);
  VectorN tau = w.tau_gravity + w.tau_observer;
  for (int i = 0; i < 3; ++i) tau += w.task_scale[i] * w.tau_task[i];
  w.tau_comp.setZero();
  if (velocity_base) {
    const double tau_b = std::clamp(tau[0], -effort_limits_[0], effort_limits_[0]);
    const double accel_des = baseAccel(tau_b);
    w.tau_comp = compensation(accel_des);
    tau += w.tau_comp;
    tau[0] = tau_b;
    w.tau_base = tau_b;
    w.base_accel_des = accel_des;
    base_rate_des_ += period_s_ * accel_des;
    const double rate_limit = model_.bodies[0].limits.velocity;
    if (rate_limit > 0.0) base_rate_des_ = std::clamp(base_rate_des_, -rate_limit, rate_limit);
  }
  const bool clipped = control_internal::clipToLimits(effort_limits_, tau);
  w.base_rate_des = base_rate_des_;

  if (!tau.allFinite() || !std::isfinite(base_rate_des_)) {
    return safeCommand(state, ControlStatus::kSafeNonFiniteOutput, command);
  }
  w.tau = tau;
  command.tau = tau;
  command.base_yaw_rate_ref = velocity_base ? base_rate_des_ : 0.0;
  observer_.recordCommand(tau);

  ControlStatus status = decoupling;
  const bool scaled = w.task_scale[0] < 1.0 || w.task_scale[1] < 1.0 || w.task_scale[2] < 1.0;
  if (scaled) status = ControlStatus::kSaturatedScaled;
  if (clipped) status = ControlStatus::kSaturatedClipped;
  return status;
}

ControlStatus HierarchicalController::safeCommand(const RobotState& state, ControlStatus why,
                                                  RobotCommand& command) noexcept {
  HierarchicalWorkspace& w = ws_;
  VectorN tau = control_internal::safeTorque(model_, w.data, state, gains_.safety.safe_damping,
                                             last_gravity_);
  if (mode_ == BaseMode::kVelocity) {
    tau[0] = 0.0;
    base_rate_des_ = 0.0;
    w.base_accel_des = 0.0;
    w.tau_base = 0.0;
  }
  for (int j = 0; j < kDof; ++j) tau[j] = std::clamp(tau[j], -effort_limits_[j], effort_limits_[j]);
  w.tau = tau;
  w.base_rate_des = base_rate_des_;
  for (int i = 0; i < 3; ++i) w.task_scale[i] = 0.0;
  command.tau = tau;
  command.base_yaw_rate_ref = 0.0;
  observer_.reset();
  w.tau_observer.setZero();
  return why;
}

double HierarchicalController::lambdaOffDiagonalRatio() const {
  const Eigen::PartialPivLU<MatrixN> lu(ws_.Jbar);
  const MatrixN Jbar_inv = lu.solve(MatrixN::Identity());
  const MatrixN Lambda = Jbar_inv.transpose() * ws_.M_w * Jbar_inv;
  double largest = Lambda.cwiseAbs().maxCoeff();
  double off = 0.0;
  for (int r = 0; r < kDof; ++r) {
    for (int c = 0; c < kDof; ++c) {
      const int block_r = r < 6 ? 0 : r - 5;
      const int block_c = c < 6 ? 0 : c - 5;
      if (block_r != block_c) off = std::max(off, std::abs(Lambda(r, c)));
    }
  }
  return largest > 0.0 ? off / largest : 0.0;
}

}  // namespace samfov
