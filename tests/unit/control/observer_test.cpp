// The disturbance observer (ObserverGains), the IMU tilt compensation and the two admittance
// variants, checked against known disturbances, frames and bounds (not against the code's own
// output). The plant is the model's own dynamics integrated by RK4 with the command held over
// each 1 ms period (a sampled controller, as on the robot).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "control_test_util.hpp"
#include "samfov/control/control_internal.hpp"
#include "samfov/control/hierarchical_controller.hpp"
#include "samfov/control/naive_controller.hpp"
#include "samfov/model/model_error.hpp"

namespace samfov {
namespace {

using test::bentConfiguration;
using test::kDeg;
using test::samModel;

constexpr double kDt = 1e-3;

struct Plant {
  VectorN q = bentConfiguration();
  VectorN qd = VectorN::Zero();
  RobotData data;
};

// One sampled period: the controller sees (q, qd), its command (plus `extra`) acts for kDt.
template <typename Controller>
void period(Controller& controller, const RobotModel& truth, Plant& plant,
            const TaskReferences& refs, const VectorN& extra) {
  RobotState state;
  state.q = plant.q;
  state.qd = plant.qd;
  RobotCommand command;
  controller.step(state, refs, command);
  const VectorN tau = command.tau + extra;
  test::rk4Step(truth, plant.data, kDt, plant.q, plant.qd,
                [&](const VectorN&, const VectorN&) { return tau; });
}

ControllerGains observerGains() {
  ControllerGains gains;
  gains.observer.delay_periods = 0;  // no latency in this loop
  return gains;
}

// A constant generalised disturbance d (unknown to the controller) is estimated: r -> d
// as a first-order lag of bandwidth K_I, and the tool ends where it was held.
TEST(DisturbanceObserver, EstimatesAConstantDisturbanceAndRemovesItsEffect) {
  const RobotModel& model = samModel();
  VectorN d;
  d << 1.5, -2.0, 3.0, 0.8, -1.0, 0.5, -0.3, 0.2;
  for (bool enabled : {true, false}) {
    ControllerGains gains = observerGains();
    gains.observer.enabled = enabled;
    HierarchicalController controller(model, gains, BaseMode::kTorque);
    Plant plant;
    const TaskReferences refs = holdCurrentReferences(model, plant.data, plant.q);
    RobotState start;
    start.q = plant.q;
    controller.reset(start);
    for (int k = 0; k < 1000; ++k) period(controller, model, plant, refs, d);
    forwardKinematics(model, plant.data, plant.q);
    const double tool_error =
        (framePose(model, plant.data, model.ee_frame).translation() - refs.T_W_Ed.translation())
            .norm();
    std::printf("observer %s: estimate error %.3e Nm, tool error %.3e m\n", enabled ? "on" : "off",
                (controller.observer().estimate() - d).norm(), tool_error);
    if (enabled) {
      EXPECT_LT((controller.observer().estimate() - d).norm(), 1e-3 * d.norm());
      EXPECT_LT(tool_error, 6e-5);  // measured 2.3e-5 m after 1 s (still converging)
    } else {
      EXPECT_GT(tool_error, 1e-3);  // what d does without the compensation
    }
  }
}

// The naive baseline gets the same compensation (a fair comparison).
TEST(DisturbanceObserver, TheNaiveBaselineIsCompensatedToo) {
  const RobotModel& model = samModel();
  VectorN d = VectorN::Zero();
  d[2] = 3.0;
  d[4] = -1.0;
  NaiveController controller(model, observerGains(), BaseMode::kTorque);
  Plant plant;
  const TaskReferences refs = holdCurrentReferences(model, plant.data, plant.q);
  for (int k = 0; k < 1000; ++k) period(controller, model, plant, refs, d);
  EXPECT_LT((controller.observer().estimate() - d).norm(), 1e-3 * d.norm());
}

// A gravity-model error (10 % mass, 1 cm COM): the compensation removes the static sag.
TEST(DisturbanceObserver, RemovesTheStaticSagOfAGravityModelError) {
  const RobotModel& truth = samModel();
  ModelError error;
  error.mass_scale = 1.1;
  error.com_offset_random_m = 0.01;
  error.seed = 1;
  const RobotModel wrong = perturbModel(truth, error);
  double sag[2] = {0.0, 0.0};
  for (int on = 0; on < 2; ++on) {
    ControllerGains gains = observerGains();
    gains.observer.enabled = on == 1;
    HierarchicalController controller(wrong, gains, BaseMode::kTorque);
    Plant plant;
    const TaskReferences refs = holdCurrentReferences(truth, plant.data, plant.q);
    for (int k = 0; k < 1500; ++k) period(controller, truth, plant, refs, VectorN::Zero());
    forwardKinematics(truth, plant.data, plant.q);
    sag[on] =
        (framePose(truth, plant.data, truth.ee_frame).translation() - refs.T_W_Ed.translation())
            .norm();
  }
  std::printf("static sag: observer off %.3e m, on %.3e m\n", sag[0], sag[1]);
  EXPECT_GT(sag[0], 2e-3);
  EXPECT_LT(sag[1], 1e-5);
}

// In contact (TaskReferences::contact) the estimate is frozen: a contact force at the tool then
// deflects it by the impedance's K_P^-1 F, as the impedance intends; without the freeze the
// observer cancels the force (it would fight the contact).
TEST(DisturbanceObserver, FrozenInContactSoContactForcesReachTheTool) {
  const RobotModel& model = samModel();
  const Eigen::Vector3d force_W(0.0, 0.0, 5.0);  // N, pushing the tool up
  const double stiffness = ControllerGains{}.ee.K_P.z();
  for (bool freeze : {true, false}) {
    HierarchicalController controller(model, observerGains(), BaseMode::kTorque);
    Plant plant;
    TaskReferences refs = holdCurrentReferences(model, plant.data, plant.q);
    for (int k = 0; k < 300; ++k) period(controller, model, plant, refs, VectorN::Zero());
    refs.contact = freeze;
    for (int k = 0; k < 1500; ++k) {
      computeAllTerms(model, plant.data, plant.q, VectorN::Zero());
      const Eigen::Isometry3d T_W_E = framePose(model, plant.data, model.ee_frame);
      Matrix6N J;
      frameBodyJacobian(model, plant.data, model.ee_frame, J);
      Vector6 wrench_E = Vector6::Zero();
      wrench_E.head<3>() = T_W_E.linear().transpose() * force_W;
      period(controller, model, plant, refs, J.transpose() * wrench_E);
    }
    forwardKinematics(model, plant.data, plant.q);
    const double dz = framePose(model, plant.data, model.ee_frame).translation().z() -
                      refs.T_W_Ed.translation().z();
    std::printf("contact %s: tool deflection %.4f mm (K_P^-1 F = %.4f mm)\n",
                freeze ? "frozen" : "not frozen", dz * 1e3, force_W.z() / stiffness * 1e3);
    if (freeze) {
      EXPECT_NEAR(dz, force_W.z() / stiffness, 0.05 * force_W.z() / stiffness);
    } else {
      EXPECT_LT(std::abs(dz), 0.05 * force_W.z() / stiffness);
    }
  }
}

// The estimate is bounded per joint by limit_Nm.
TEST(DisturbanceObserver, TheCompensationIsBounded) {
  const RobotModel& model = samModel();
  ControllerGains gains = observerGains();
  gains.observer.limit_Nm.setConstant(0.5);
  HierarchicalController controller(model, gains, BaseMode::kTorque);
  Plant plant;
  const TaskReferences refs = holdCurrentReferences(model, plant.data, plant.q);
  VectorN d = VectorN::Constant(2.0);
  for (int k = 0; k < 400; ++k) period(controller, model, plant, refs, d);
  EXPECT_LE(controller.observer().estimate().cwiseAbs().maxCoeff(), 0.5);
  EXPECT_GT(controller.observer().residual().cwiseAbs().minCoeff(), 1.0);
}

// The tilt compensation: references given in W land, in the model's frame S, where a W-fixed
// pose sits when S is tilted by Rx(roll) Ry(pitch) about p_W_S; and the twist of the W-fixed
// frame seen from the rotating S matches a finite difference of that pose.
TEST(PlatformTilt, ReferencesInTheSuspensionFrame) {
  TaskReferences in_W;
  in_W.T_W_Ed.translation() = Eigen::Vector3d(0.35, 0.02, 0.37);
  in_W.T_W_Ed.linear() = Eigen::AngleAxisd(3.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d p_W_S(0.0, 0.0, 2.6);
  PlatformImu imu;
  imu.valid = true;
  imu.roll = 0.012;
  imu.pitch = -0.007;
  imu.roll_rate = 0.03;
  imu.pitch_rate = -0.02;
  const TaskReferences in_S = control_internal::referencesInSuspensionFrame(in_W, imu, p_W_S);
  // Independent composition: T_W_S = Trans(p_S) R Trans(-p_S).
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(imu.roll, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(imu.pitch, Eigen::Vector3d::UnitY()))
                                .toRotationMatrix();
  Eigen::Isometry3d T_W_S = Eigen::Isometry3d::Identity();
  T_W_S.translate(p_W_S).rotate(R).translate(-p_W_S);
  EXPECT_LT(((T_W_S * in_S.T_W_Ed).matrix() - in_W.T_W_Ed.matrix()).norm(), 1e-12);
  // Finite difference of T_S_Ed over the tilt motion.
  const double h = 1e-6;
  PlatformImu later = imu;
  later.roll += h * imu.roll_rate;
  later.pitch += h * imu.pitch_rate;
  const TaskReferences in_S_later =
      control_internal::referencesInSuspensionFrame(in_W, later, p_W_S);
  const Eigen::Isometry3d dT = in_S.T_W_Ed.inverse() * in_S_later.T_W_Ed;  // body increment
  const Eigen::AngleAxisd dR(dT.linear());
  Vector6 twist_fd;
  twist_fd.head<3>() = dT.translation() / h;
  twist_fd.tail<3>() = dR.angle() * dR.axis() / h;
  EXPECT_LT((twist_fd - in_S.V_d).norm(), 1e-5 * twist_fd.norm());
  // Without a valid IMU nothing changes.
  imu.valid = false;
  const TaskReferences same = control_internal::referencesInSuspensionFrame(in_W, imu, p_W_S);
  EXPECT_EQ((same.T_W_Ed.matrix() - in_W.T_W_Ed.matrix()).norm(), 0.0);
}

// The complementary filter passes a constant tilt and a ramp (the rate integrated), and divides
// white angle noise by about sqrt(2 tau / dt).
TEST(PlatformTilt, ImuFilterKeepsTheSignalAndRemovesNoise) {
  control_internal::ImuTiltFilter filter;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1e-3);
  double sum_sq_raw = 0.0, sum_sq_filtered = 0.0;
  int n = 0;
  const double rate = 0.01, tau = 0.2;
  for (int k = 0; k < 5000; ++k) {
    PlatformImu imu;
    imu.valid = true;
    const double truth = 0.005 + rate * k * kDt;
    imu.roll = truth + noise(rng);
    imu.pitch = -0.003;
    imu.roll_rate = rate;
    const PlatformImu out = filter.update(imu, kDt, tau);
    if (k > 2000) {
      sum_sq_raw += std::pow(imu.roll - truth, 2);
      sum_sq_filtered += std::pow(out.roll - truth, 2);
      ++n;
      EXPECT_NEAR(out.pitch, -0.003, 1e-12);
    }
  }
  const double gain = std::sqrt(sum_sq_raw / sum_sq_filtered);
  std::printf("IMU filter: noise reduced %.1fx (sqrt(2 tau/dt) = %.1f)\n", gain,
              std::sqrt(2.0 * tau / kDt));
  EXPECT_GT(gain, 0.5 * std::sqrt(2.0 * tau / kDt));
}

// A stalled base (the inner loop cannot move it: measured rate 0) under a constant yaw error:
// with the paper's (21) on qd_b,des the rate reference is bounded by tau_b / D_adm; with the
// measured-rate damping it grows until the URDF rate limit clamps it.
TEST(AdmittanceVariants, StalledBase) {
  const RobotModel& model = samModel();
  RobotData data;
  const VectorN q = bentConfiguration();
  for (AdmittanceDamping variant :
       {AdmittanceDamping::kCommandedRate, AdmittanceDamping::kMeasuredRate}) {
    ControllerGains gains = observerGains();
    gains.admittance.damping_on = variant;
    HierarchicalController controller(model, gains, BaseMode::kVelocity);
    TaskReferences refs = holdCurrentReferences(model, data, q);
    refs.yaw_d = q[0] + 20.0 * kDeg;
    RobotState state;
    state.q = q;
    controller.reset(state);
    RobotCommand command;
    double tau_b_max = 0.0, rate_max = 0.0;
    for (int k = 0; k < 20000; ++k) {
      controller.step(state, refs, command);
      tau_b_max = std::max(tau_b_max, std::abs(controller.workspace().tau_base));
      rate_max = std::max(rate_max, std::abs(command.base_yaw_rate_ref));
    }
    const double bound = tau_b_max / gains.admittance.damping;
    std::printf("%s: qd_b,des peak %.4f rad/s, tau_b / D_adm %.4f rad/s, URDF limit %.3f\n",
                variant == AdmittanceDamping::kCommandedRate ? "commanded-rate" : "measured-rate",
                rate_max, bound, model.bodies[0].limits.velocity);
    if (variant == AdmittanceDamping::kCommandedRate) {
      EXPECT_LE(rate_max, bound * (1.0 + 1e-9));
    } else {
      EXPECT_GT(rate_max, 3.0 * bound);
      EXPECT_NEAR(rate_max, model.bodies[0].limits.velocity, 1e-9);
    }
  }
}

}  // namespace
}  // namespace samfov
