// The realistic truth (SimParams, realisticSimParams()): the latency delay lines against the
// same simulator fed a hand-delayed sequence, encoder quantisation, the suspended platform's
// kinematics against the model's forward kinematics tilted about S, its static equilibrium, the
// oscillation damper, the IMU's noise and bias, and the series-elastic joints.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <vector>

#include "samfov/model/dynamics.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/sim/bullet_simulator.hpp"
#include "sim_test_util.hpp"

namespace samfov {
namespace {

using simtest::bentPose;
using simtest::samModel;

// A command that changes every period (so a shift by whole periods shows).
RobotCommand commandAt(int k, const VectorN& hold) {
  RobotCommand c;
  c.tau = hold;
  c.tau[2] += 3.0 * std::sin(0.05 * k);
  c.tau[6] += 0.5 * std::cos(0.07 * k);
  return c;
}

VectorN gravityAt(const VectorN& q) {
  RobotData data;
  return computeGravity(samModel(), data, q);
}

// A command latency of N periods is the undelayed simulator fed c_{max(0, k - N)}: bit-identical.
TEST(RealisticTruth, CommandLatencyShiftsTheCommandByWholePeriods) {
  const VectorN hold = gravityAt(bentPose());
  for (int latency : {1, 3}) {
    SimParams delayed_params;
    delayed_params.command_latency_periods = latency;
    BulletSimulator delayed(samModel(), delayed_params);
    BulletSimulator reference(samModel(), SimParams());
    delayed.reset(bentPose());
    reference.reset(bentPose());
    for (int k = 0; k < 200; ++k) {
      delayed.write(commandAt(k, hold));
      reference.write(commandAt(std::max(0, k - latency), hold));
      delayed.advance();
      reference.advance();
      ASSERT_EQ((delayed.trueQ() - reference.trueQ()).norm(), 0.0) << "period " << k;
    }
    EXPECT_GT((delayed.trueQ() - bentPose()).norm(), 1e-4);  // the commands did move the arm
  }
}

// read() with a measurement latency of M periods returns the true state of M periods earlier.
TEST(RealisticTruth, MeasurementLatencyReturnsOlderSamples) {
  SimParams params;
  params.measurement_latency_periods = 2;
  BulletSimulator sim(samModel(), params);
  sim.reset(bentPose());
  std::vector<VectorN> history{sim.trueQ()};
  const VectorN hold = gravityAt(bentPose());
  for (int k = 0; k < 50; ++k) {
    const RobotState state = sim.read();
    const VectorN& expected = history[static_cast<std::size_t>(std::max(0, k - 2))];
    ASSERT_EQ((state.q - expected).norm(), 0.0) << "period " << k;
    EXPECT_DOUBLE_EQ(state.time_s, sim.time());
    sim.write(commandAt(k, hold));
    sim.advance();
    history.push_back(sim.trueQ());
  }
}

TEST(RealisticTruth, EncoderQuantisation) {
  SimParams params;
  params.q_quantum_rad = 1e-4;
  BulletSimulator sim(samModel(), params);
  VectorN q = bentPose();
  q[2] += 3.3e-5;
  sim.reset(q);
  const RobotState state = sim.read();
  for (int i = 0; i < kDof; ++i) {
    const double steps = state.q[i] / params.q_quantum_rad;
    EXPECT_NEAR(steps, std::round(steps), 1e-9);
    EXPECT_LE(std::abs(state.q[i] - sim.trueQ()[i]), 0.5 * params.q_quantum_rad + 1e-15);
  }
}

// The suspended platform: every body's pose is the model's forward kinematics tilted by
// Rx(roll) Ry(pitch) about the suspension point S, which sits cable_length above the yaw joint.
TEST(RealisticTruth, SuspendedBodyPosesAreTheModelTiltedAboutS) {
  const SimParams params = realisticSimParams();
  BulletSimulator sim(samModel(), params);
  sim.reset(bentPose());
  const Eigen::Vector3d p_S = sim.suspensionPoint();
  EXPECT_NEAR(p_S.z() - samModel().bodies[0].T_parent_joint.translation().z(),
              params.suspension.cable_length_m, 1e-12);
  for (int k = 0; k < 300; ++k) sim.advance();  // let it swing a little (no command: it falls)
  const PlatformTiltState tilt = sim.platformTilt();
  EXPECT_GT(std::abs(tilt.roll) + std::abs(tilt.pitch), 1e-4);
  RobotData data;
  forwardKinematics(samModel(), data, sim.trueQ());
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(tilt.roll, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(tilt.pitch, Eigen::Vector3d::UnitY()))
                                .toRotationMatrix();
  for (int i = 0; i < kDof; ++i) {
    const Eigen::Isometry3d model_pose = data.T_W_body[static_cast<std::size_t>(i)];
    const Eigen::Vector3d p = p_S + R * (model_pose.translation() - p_S);
    const Eigen::Isometry3d truth = sim.trueBodyPose(i);
    EXPECT_LT((truth.translation() - p).norm(), 1e-9) << "body " << i;
    EXPECT_LT((truth.linear() - R * model_pose.linear()).norm(), 1e-9) << "body " << i;
  }
}

// reset() starts at the static tilt: the moment of gravity about S (from the model's masses and
// the true COM positions) balances the damper's levelling torque, and the platform stays put
// while the arm is held by its (tilted) gravity torques.
TEST(RealisticTruth, SuspendedPlatformStartsAtItsStaticTilt) {
  const SimParams params = realisticSimParams();
  BulletSimulator sim(samModel(), params);
  sim.reset(bentPose());
  const PlatformTiltState tilt = sim.platformTilt();
  const Eigen::Vector3d p_S = sim.suspensionPoint();
  const RobotModel& model = samModel();
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (int i = 0; i < kDof; ++i) {
    const Eigen::Vector3d com = sim.trueBodyPose(i) * model.bodies[i].com;
    moment += model.bodies[i].mass * (com - p_S).cross(model.gravity_W);
  }
  const double K = params.suspension.damper_stiffness_Nm_rad;
  const Eigen::Vector3d pitch_axis =
      Eigen::AngleAxisd(tilt.roll, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitY();
  std::printf("static tilt: roll %.4f deg, pitch %.4f deg\n", tilt.roll * 180 / M_PI,
              tilt.pitch * 180 / M_PI);
  EXPECT_NEAR(moment.x() - K * tilt.roll, 0.0, 1e-8);
  EXPECT_NEAR(moment.dot(pitch_axis) - K * tilt.pitch, 0.0, 1e-8);
  EXPECT_GT(std::abs(tilt.roll) + std::abs(tilt.pitch), 1e-3);  // this pose's COM is off the axis
}

// The oscillation damper: a swing decays with it and barely without it (its force limit 0).
TEST(RealisticTruth, OscillationDamperDampsTheSwing) {
  double amplitude[2] = {0.0, 0.0};
  for (int damped = 0; damped < 2; ++damped) {
    SimParams params;
    params.suspension.enabled = true;
    params.joint_position_limits = false;
    if (damped == 0) params.suspension.damper_force_limit_N = 0.0;
    BulletSimulator sim(samModel(), params);
    VectorN qd = VectorN::Zero();
    sim.reset(bentPose(), qd);
    const double pitch_static = sim.platformTilt().pitch;
    // Kick: a horizontal push through the arm's base yaw (the platform) for 0.1 s.
    sim.setExternalForce(0, Eigen::Vector3d(60.0, 0.0, 0.0), Eigen::Vector3d::Zero());
    RobotCommand hold;
    for (int k = 0; k < 5000; ++k) {
      if (k == 100) sim.setExternalForce(0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
      // hold the arm rigid-ish with a joint PD about the start (the platform swings freely)
      hold.tau.setZero();
      for (int i = 1; i < kDof; ++i) {
        hold.tau[i] = -400.0 * (sim.trueQ()[i] - bentPose()[i]) - 20.0 * sim.trueQd()[i];
      }
      hold.tau += gravityAt(sim.trueQ());
      hold.tau[0] = 0.0;
      sim.write(hold);
      sim.advance();
      if (k > 4000) {
        amplitude[damped] =
            std::max(amplitude[damped], std::abs(sim.platformTilt().pitch - pitch_static));
      }
    }
  }
  std::printf("swing amplitude after 4 s: undamped %.4f deg, damped %.4f deg\n",
              amplitude[0] * 180 / M_PI, amplitude[1] * 180 / M_PI);
  EXPECT_GT(amplitude[0], 10.0 * amplitude[1]);
}

// The IMU: the measured tilt is the truth plus a constant bias of +-imu_tilt_bias_rad per axis in
// the platform's frame (turned by the yaw into the suspension angles) and white noise of
// imu_tilt_noise_std_rad (sample statistics over 4000 periods, the arm falling and the base
// turning under the reaction).
TEST(RealisticTruth, ImuNoiseAndBias) {
  SimParams params;
  params.suspension.enabled = true;
  params.imu_tilt_noise_std_rad = 2e-4;
  params.imu_tilt_bias_rad = 1e-3;
  BulletSimulator sim(samModel(), params);
  sim.reset(bentPose());
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double sum_sq = 0.0;
  const int n = 4000;
  double yaw_span = 0.0;
  for (int k = 0; k < n; ++k) {
    const RobotState state = sim.read();
    ASSERT_TRUE(state.imu.valid);
    const Eigen::Vector2d e(state.imu.roll - sim.platformTilt().roll,
                            state.imu.pitch - sim.platformTilt().pitch);
    const double yaw = sim.trueQ()[0];
    yaw_span = std::max(yaw_span, std::abs(yaw - bentPose()[0]));
    const Eigen::Vector2d e_B = Eigen::Rotation2Dd(-yaw) * e;  // back into the platform's axes
    sum += e_B;
    sum_sq += e_B.squaredNorm();
    sim.advance();
  }
  const Eigen::Vector2d mean = sum / n;
  const double std_dev = std::sqrt(sum_sq / (2.0 * n) - 0.5 * mean.squaredNorm());
  std::printf(
      "IMU: bias in the platform frame (%.3e, %.3e) rad, noise %.3e rad, yaw span %.3f rad\n",
      mean.x(), mean.y(), std_dev, yaw_span);
  EXPECT_NEAR(std::abs(mean.x()), params.imu_tilt_bias_rad, 4.0 * 2e-4 / std::sqrt(n));
  EXPECT_NEAR(std::abs(mean.y()), params.imu_tilt_bias_rad, 4.0 * 2e-4 / std::sqrt(n));
  EXPECT_NEAR(std_dev, 2e-4, 0.1 * 2e-4);
  // Without the suspension there is no IMU.
  BulletSimulator fixed(samModel(), SimParams());
  fixed.reset(bentPose());
  EXPECT_FALSE(fixed.read().imu.valid);
}

// Series-elastic joints: the torque loop makes the joint torque follow a step of the command as
// a second-order response of the documented bandwidth (clamped link: the arm held at its limit
// is not needed, the wrist's deflection settles before the link moves much); at rest under
// gravity compensation the joint torques equal the command and the arm holds still.
TEST(RealisticTruth, ElasticJointsFollowTheCommandThroughTheTorqueLoop) {
  SimParams params;
  params.elastic.enabled = true;
  BulletSimulator sim(samModel(), params);
  const VectorN q0 = bentPose();
  sim.reset(q0);
  RobotCommand command;
  command.tau = gravityAt(q0);
  for (int k = 0; k < 1000; ++k) {
    command.tau = gravityAt(sim.trueQ());
    for (int i = 1; i < kDof; ++i) command.tau[i] -= 5.0 * sim.trueQd()[i];
    sim.write(command);
    sim.advance();
  }
  std::printf("elastic: drift %.3e rad, joint torque error %.3e Nm\n", (sim.trueQ() - q0).norm(),
              (sim.elasticJointTorque() - command.tau).tail<7>().norm());
  EXPECT_LT((sim.trueQ() - q0).norm(), 1e-3);
  EXPECT_LT((sim.elasticJointTorque() - command.tau).tail<7>().norm(), 1e-2);
  // A 2 Nm step on E1: the torque loop lags it (after one 1 ms period less than half has
  // reached the link; 2 / omega = 4 ms), then the joint torque approaches the step, less the
  // part that accelerates the apparent motor inertia K / omega^2 with the link (measured: peak
  // 1.57 Nm within 0.1 s).
  const double before = sim.elasticJointTorque()[3];
  command.tau[3] += 2.0;
  double first = 0.0, peak = 0.0;
  for (int k = 0; k < 100; ++k) {
    sim.write(command);
    sim.advance();
    if (k == 0) first = sim.elasticJointTorque()[3] - before;
    peak = std::max(peak, sim.elasticJointTorque()[3] - before);
  }
  std::printf("elastic: E1 joint torque after 1 ms %.3f, peak %.3f of 2 Nm\n", first, peak);
  EXPECT_LT(first, 1.0);
  EXPECT_GT(first, 0.0);
  EXPECT_GT(peak, 1.2);
  EXPECT_LT(peak, 2.2);
}

// realisticSimParams() is what the issue names: FRI latency, friction on, quantisation, noise,
// the suspension with its IMU; SimParams() is the idealised loop.
TEST(RealisticTruth, DefaultsOfTheTwoLoops) {
  const SimParams real = realisticSimParams();
  EXPECT_EQ(real.command_latency_periods, 1);
  EXPECT_GT(real.coulomb_friction_Nm.tail<7>().minCoeff(), 0.0);
  EXPECT_GT(real.viscous_friction_Nms.tail<7>().minCoeff(), 0.0);
  EXPECT_EQ(real.coulomb_friction_Nm[0], 0.0);
  EXPECT_GT(real.q_quantum_rad, 0.0);
  EXPECT_TRUE(real.suspension.enabled);
  EXPECT_FALSE(real.elastic.enabled);
  const SimParams ideal;
  EXPECT_EQ(ideal.command_latency_periods, 0);
  EXPECT_EQ(ideal.coulomb_friction_Nm.norm(), 0.0);
  EXPECT_FALSE(ideal.suspension.enabled);
  EXPECT_EQ(ideal.q_quantum_rad, 0.0);
}

}  // namespace
}  // namespace samfov
