// Closed loops integrated with the model's own forward dynamics (RK4 of M^-1 (tau - C qd - g)):
// the decoupled closed-loop dynamics (15) along a run, the 50 deg yaw step (settling within 5 s,
// tool tip held), the naive baseline for comparison, and the admittance base (21).

#include <gtest/gtest.h>

#include <cstdio>
#include <type_traits>

#include "control_test_util.hpp"
#include "samfov/control/hierarchical_controller.hpp"
#include "samfov/control/naive_controller.hpp"
#include "samfov/control/setpoint_shaper.hpp"
#include "samfov/core/rotation.hpp"

namespace samfov {
namespace {

using test::bentConfiguration;
using test::kDeg;
using test::samModel;

constexpr double kDt = 1e-3;
constexpr double kStepAt = 0.5;
constexpr double kStepDeg = 50.0;

struct RunResult {
  double ee_pos_dev_max = 0.0;  // m, from the pose at the step
  double ee_rot_dev_max = 0.0;  // deg
  double settle_time = 1e9;     // s after the step (2 % band)
  double yaw_final_deg = 0.0;
  double eq15_residual_max = 0.0;  // relative
  double peak_yaw_rate = 0.0;
  int bad_status = 0;
};

// Torque-mode run with continuous-time control (the controller is evaluated at every RK4 stage).
template <typename Controller>
RunResult runTorqueMode(Controller& controller, double duration, bool check_eq15,
                        double step_deg = kStepDeg) {
  const RobotModel& model = controller.model();
  RobotData data;
  VectorN q = bentConfiguration();
  VectorN qd = VectorN::Zero();
  TaskReferences refs = holdCurrentReferences(model, data, q);
  const Eigen::Isometry3d T_hold = refs.T_W_Ed;
  YawReferenceGenerator yaw(model, test::paperGains().shaper);
  yaw.reset(q);
  RunResult result;
  double last_outside = 0.0;
  const double target = step_deg * kDeg;
  RobotState state;
  RobotCommand command;
  const int steps = static_cast<int>(duration / kDt);
  for (int k = 0; k < steps; ++k) {
    const double t = k * kDt;
    if (t >= kStepAt) yaw.setTarget(target, q);
    const ShapedReference r = yaw.advance(kDt);
    refs.yaw_d = r.position;
    refs.yaw_rate_d = r.rate;
    refs.yaw_accel_d = r.accel;

    if (check_eq15) {
      // Eq. (15): Lambda_i nudot_i + mu_ii nu_i = F_ci, with nudot from the true dynamics.
      if constexpr (std::is_same_v<Controller, HierarchicalController>) {
        state.q = q;
        state.qd = qd;
        const ControlStatus status = controller.step(state, refs, command);
        if (status != ControlStatus::kOk) {
          if (result.bad_status < 3) std::printf("t=%.3f status %s\n", t, toString(status));
          ++result.bad_status;
        }
        const HierarchicalWorkspace& w = controller.workspace();
        const VectorN qdd = test::forwardDynamics(model, data, q, qd, command.tau);
        const VectorN nu_dot = w.Jbar_dot * qd + w.Jbar * qdd;
        VectorN lhs = w.Lambda * nu_dot;
        lhs.head<6>() += w.mu.topLeftCorner<6, 6>() * w.nu.head<6>();
        lhs[kTask2Row] += w.mu(kTask2Row, kTask2Row) * w.nu[kTask2Row];
        lhs[kTask3Row] += w.mu(kTask3Row, kTask3Row) * w.nu[kTask3Row];
        const double residual =
            (lhs.head<6>() - w.F_c.head<6>()).norm() / (w.F_c.head<6>().norm() + 1e-3) +
            std::abs(lhs[kTask2Row] - w.F_c[kTask2Row]) / (std::abs(w.F_c[kTask2Row]) + 1e-3) +
            std::abs(lhs[kTask3Row] - w.F_c[kTask3Row]) / (std::abs(w.F_c[kTask3Row]) + 1e-3);
        result.eq15_residual_max = std::max(result.eq15_residual_max, residual);
      }
    }
    test::rk4Step(model, data, kDt, q, qd, [&](const VectorN& qq, const VectorN& vv) {
      RobotState s;
      s.q = qq;
      s.qd = vv;
      RobotCommand c;
      const ControlStatus status = controller.step(s, refs, c);
      if (isSafeFallback(status)) ++result.bad_status;
      return c.tau;
    });

    const double t_next = (k + 1) * kDt;
    if (t_next >= kStepAt) {
      forwardKinematics(model, data, q);
      const Eigen::Isometry3d T = framePose(model, data, model.ee_frame);
      result.ee_pos_dev_max =
          std::max(result.ee_pos_dev_max, (T.translation() - T_hold.translation()).norm());
      result.ee_rot_dev_max = std::max(
          result.ee_rot_dev_max, rotationAngle(T_hold.linear().transpose() * T.linear()) / kDeg);
      if (std::abs(q[0] - target) > 0.02 * target) last_outside = t_next;
      result.peak_yaw_rate = std::max(result.peak_yaw_rate, std::abs(qd[0]));
    }
  }
  result.settle_time = last_outside - kStepAt;
  result.yaw_final_deg = q[0] / kDeg;
  return result;
}

TEST(ClosedLoopTorque, DecoupledDynamicsHoldAlongAYawStep) {
  HierarchicalController controller(samModel(), test::paperGains(), BaseMode::kTorque);
  const RunResult r = runTorqueMode(controller, 3.0, true);
  std::printf("eq. (15) residual max (relative): %.3e\n", r.eq15_residual_max);
  EXPECT_EQ(r.bad_status, 0);
  EXPECT_LT(r.eq15_residual_max, 1e-8);
}

TEST(ClosedLoopTorque, FiftyDegreeYawStepSettlesWithinFiveSecondsAndHoldsTheToolTip) {
  HierarchicalController controller(samModel(), test::paperGains(), BaseMode::kTorque);
  const RunResult r = runTorqueMode(controller, kStepAt + 6.0, false);
  std::printf(
      "hierarchical torque: settle %.3f s, yaw final %.4f deg, EE dev %.3e m / %.3e deg, "
      "peak yaw rate %.3f rad/s\n",
      r.settle_time, r.yaw_final_deg, r.ee_pos_dev_max, r.ee_rot_dev_max, r.peak_yaw_rate);
  EXPECT_EQ(r.bad_status, 0);
  EXPECT_LT(r.settle_time, 5.0);
  EXPECT_NEAR(r.yaw_final_deg, kStepDeg, 0.02 * kStepDeg);
  EXPECT_LT(r.ee_pos_dev_max, 1e-4);  // exact model: only the piecewise-constant references
  EXPECT_LT(r.ee_rot_dev_max, 0.01);
}

TEST(ClosedLoopTorque, DecoupledDynamicsHoldOnTheOffsetMount) {
  HierarchicalController controller(test::offsetMountModel(), test::paperGains(),
                                    BaseMode::kTorque);
  const RunResult r = runTorqueMode(controller, 4.0, true, 20.0);
  std::printf("offset mount: eq. (15) residual max (relative): %.3e, EE dev %.3e m\n",
              r.eq15_residual_max, r.ee_pos_dev_max);
  EXPECT_EQ(r.bad_status, 0);
  EXPECT_LT(r.eq15_residual_max, 1e-8);
  EXPECT_LT(r.ee_pos_dev_max, 1e-4);
}

// On SAM's URDF the yaw axis and A1 are collinear, so a base torque cannot reach the tool tip
// (J1 M^-1 e_0 = 0) and even the naive law holds it; the off-axis mount shows the difference.
TEST(ClosedLoopTorque, NaiveBaselineDisturbsTheToolTipFarMoreOnTheOffsetMount) {
  HierarchicalController hierarchical(test::offsetMountModel(), test::paperGains(),
                                      BaseMode::kTorque);
  NaiveController naive(test::offsetMountModel(), test::paperGains(), BaseMode::kTorque);
  const RunResult h = runTorqueMode(hierarchical, kStepAt + 3.0, false, 20.0);
  const RunResult n = runTorqueMode(naive, kStepAt + 3.0, false, 20.0);
  std::printf(
      "offset mount, 20 deg step: naive EE dev %.3e m / %.3f deg (hierarchical %.3e m); ratio "
      "%.1f\n",
      n.ee_pos_dev_max, n.ee_rot_dev_max, h.ee_pos_dev_max, n.ee_pos_dev_max / h.ee_pos_dev_max);
  EXPECT_GT(n.ee_pos_dev_max, 10.0 * h.ee_pos_dev_max);
  // The naive yaw PD visibly pushes the tool tip (2.85e-4 m with the 0.3 m test mount and the
  // default start configuration of the off-axis SAM; 3.7e-4 m with the earlier start).
  EXPECT_GT(n.ee_pos_dev_max, 2e-4);
}

// The paper's pure regulation (no yaw feed-forward): the shaped reference still reaches the
// target within the 5 s of Fig. 3, only with more lag.
TEST(ClosedLoopTorque, FiftyDegreeStepWithoutYawFeedForwardAlsoSettles) {
  ControllerGains gains = test::paperGains();
  gains.yaw.feedforward = false;
  HierarchicalController controller(samModel(), gains, BaseMode::kTorque);
  const RunResult r = runTorqueMode(controller, kStepAt + 6.0, false);
  std::printf(
      "hierarchical torque, no yaw feed-forward: settle %.3f s, yaw final %.4f deg, EE dev "
      "%.3e m\n",
      r.settle_time, r.yaw_final_deg, r.ee_pos_dev_max);
  EXPECT_LT(r.settle_time, 5.0);
  EXPECT_LT(r.ee_pos_dev_max, 1e-4);
}

// Velocity-controlled base: an inner yaw-rate loop with finite gain tracks the controller's
// yaw-rate reference; the controller runs at 1 kHz with a zero-order hold.
template <typename Controller>
RunResult runAdmittanceWith(Controller& controller, double duration, double inner_gain,
                            double* final_rate_ref, double step_deg = kStepDeg) {
  const RobotModel& model = controller.model();
  RobotData data;
  VectorN q = bentConfiguration();
  VectorN qd = VectorN::Zero();
  TaskReferences refs = holdCurrentReferences(model, data, q);
  const Eigen::Isometry3d T_hold = refs.T_W_Ed;
  YawReferenceGenerator yaw(model, test::paperGains().shaper);
  yaw.reset(q);
  RobotState state;
  state.q = q;
  controller.reset(state);
  RunResult result;
  double last_outside = 0.0;
  const double target = step_deg * kDeg;
  RobotCommand command;
  for (int k = 0; k < static_cast<int>(duration / kDt); ++k) {
    const double t = k * kDt;
    if (t >= kStepAt) yaw.setTarget(target, q);
    const ShapedReference r = yaw.advance(kDt);
    refs.yaw_d = r.position;
    refs.yaw_rate_d = r.rate;
    refs.yaw_accel_d = r.accel;
    state.q = q;
    state.qd = qd;
    const ControlStatus status = controller.step(state, refs, command);
    if (status != ControlStatus::kOk) ++result.bad_status;
    const double rate_ref = command.base_yaw_rate_ref;
    test::rk4Step(model, data, kDt, q, qd, [&](const VectorN&, const VectorN& vv) {
      VectorN tau = command.tau;
      tau[0] = inner_gain * (rate_ref - vv[0]);
      return tau;
    });
    const double t_next = (k + 1) * kDt;
    if (t_next >= kStepAt) {
      forwardKinematics(model, data, q);
      const Eigen::Isometry3d T = framePose(model, data, model.ee_frame);
      result.ee_pos_dev_max =
          std::max(result.ee_pos_dev_max, (T.translation() - T_hold.translation()).norm());
      result.ee_rot_dev_max = std::max(
          result.ee_rot_dev_max, rotationAngle(T_hold.linear().transpose() * T.linear()) / kDeg);
      if (std::abs(q[0] - target) > 0.02 * target) last_outside = t_next;
      result.peak_yaw_rate = std::max(result.peak_yaw_rate, std::abs(qd[0]));
    }
  }
  result.settle_time = last_outside - kStepAt;
  result.yaw_final_deg = q[0] / kDeg;
  *final_rate_ref = controller.admittanceRate();
  return result;
}

RunResult runAdmittance(double duration, double inner_gain, double* final_rate_ref,
                        const ControllerGains& gains = test::paperGains()) {
  HierarchicalController controller(samModel(), gains, BaseMode::kVelocity);
  return runAdmittanceWith(controller, duration, inner_gain, final_rate_ref);
}

TEST(ClosedLoopAdmittance, FiftyDegreeYawStepThroughTheAdmittance) {
  double final_rate = 0.0;
  const RunResult r = runAdmittance(kStepAt + 8.0, 400.0, &final_rate);
  std::printf(
      "hierarchical admittance: settle %.3f s, yaw final %.4f deg, EE dev %.3e m / %.3e "
      "deg, peak yaw rate %.3f rad/s\n",
      r.settle_time, r.yaw_final_deg, r.ee_pos_dev_max, r.ee_rot_dev_max, r.peak_yaw_rate);
  EXPECT_EQ(r.bad_status, 0);
  EXPECT_NEAR(r.yaw_final_deg, kStepDeg, 0.02 * kStepDeg);
  EXPECT_LT(r.ee_pos_dev_max, 2e-3);
  EXPECT_LT(std::abs(final_rate), 1e-2);
}

TEST(ClosedLoopAdmittance, WithoutYawFeedForwardTheResponseIsSlowerThanInTorqueMode) {
  ControllerGains gains = test::paperGains();
  gains.yaw.feedforward = false;
  double final_rate = 0.0;
  const RunResult adm = runAdmittance(kStepAt + 12.0, 400.0, &final_rate, gains);
  HierarchicalController torque(samModel(), gains, BaseMode::kTorque);
  const RunResult tq = runTorqueMode(torque, kStepAt + 12.0, false);
  std::printf(
      "no yaw feed-forward: admittance settle %.3f s (peak rate %.3f rad/s, EE dev %.3e m) "
      "vs torque %.3f s (peak rate %.3f rad/s)\n",
      adm.settle_time, adm.peak_yaw_rate, adm.ee_pos_dev_max, tq.settle_time, tq.peak_yaw_rate);
  EXPECT_EQ(adm.bad_status, 0);
  EXPECT_GT(adm.settle_time, tq.settle_time);
  EXPECT_LE(adm.peak_yaw_rate, tq.peak_yaw_rate);
  EXPECT_NEAR(adm.yaw_final_deg, kStepDeg, 0.02 * kStepDeg);
  EXPECT_LT(adm.ee_pos_dev_max, 2e-3);
}

// Regression: behind an inner loop with a finite gain (time constant M_bb / K_v of tens of ms) the
// hierarchy must still keep the tool tip far better than the naive baseline on an off-axis mount.
// With the damping of (21) on qd_b,des instead of the measured rate it was WORSE than the naive
// one (Bullet, 0.15 m mount: 4.95e-5 m vs 2.89e-5 m).
TEST(ClosedLoopAdmittance, HierarchyBeatsTheNaiveBaselineBehindALaggingInnerLoop) {
  ControllerGains gains = test::paperGains();
  gains.yaw.feedforward = false;  // the paper's pure regulation, as in Fig. 4
  for (const double inner_gain : {100.0, 200.0}) {
    HierarchicalController hierarchical(test::offsetMountModel(), gains, BaseMode::kVelocity);
    NaiveController naive(test::offsetMountModel(), gains, BaseMode::kVelocity);
    double rate_h = 0.0, rate_n = 0.0;
    // A 20 deg step, as the torque-mode offset-mount tests: the 0.3 m mount's larger arm
    // motion must stay clear of the torque limits (status kOk) from the default start.
    const RunResult h = runAdmittanceWith(hierarchical, kStepAt + 4.0, inner_gain, &rate_h, 20.0);
    const RunResult n = runAdmittanceWith(naive, kStepAt + 4.0, inner_gain, &rate_n, 20.0);
    std::printf(
        "offset mount, admittance, inner gain %.0f Nms/rad: EE dev hierarchical %.3e m, naive "
        "%.3e m (ratio %.1f)\n",
        inner_gain, h.ee_pos_dev_max, n.ee_pos_dev_max, n.ee_pos_dev_max / h.ee_pos_dev_max);
    EXPECT_EQ(h.bad_status, 0);
    EXPECT_LT(5.0 * h.ee_pos_dev_max, n.ee_pos_dev_max) << "inner gain " << inner_gain;
  }
}

}  // namespace
}  // namespace samfov
