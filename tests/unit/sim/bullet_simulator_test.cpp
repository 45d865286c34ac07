// The Bullet multibody against the model it was built from: poses, forward dynamics (peer test),
// energy conservation, the base's inner velocity loop, truth friction, and command hygiene.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

#include "samfov/core/error.hpp"
#include "samfov/model/dynamics.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/sim/bullet_simulator.hpp"
#include "sim_test_util.hpp"

namespace samfov {
namespace {

using simtest::bentPose;
using simtest::samModel;

RobotModel gravityFree() {
  RobotModel model = samModel();
  model.gravity_W.setZero();
  return model;
}

TEST(BulletSimulator, BodyPosesMatchModelForwardKinematics) {
  const RobotModel& model = samModel();
  BulletSimulator sim(model, SimParams());
  RobotData data;
  std::mt19937 rng(7);
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const VectorN q = simtest::randomConfiguration(model, rng);
    sim.reset(q);
    forwardKinematics(model, data, q);
    for (int i = 0; i < kDof; ++i) {
      const Eigen::Isometry3d T_sim = sim.trueBodyPose(i);
      worst = std::max(worst, (T_sim.matrix() - data.T_W_body[i].matrix()).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(worst, 1e-12);
}

// Peer test: Bullet's semi-implicit Euler updates qd += h qdd(q, qd) from the start state, so
// one step's velocity difference is Bullet's forward-dynamics acceleration without truncation
// error. It must equal M^-1 (tau - C qd - g) of the model (CRBA + Christoffel C + g).
TEST(BulletSimulator, AccelerationsMatchModelForwardDynamics) {
  const RobotModel& model = samModel();
  SimParams params;
  params.dt_s = 1e-4;
  params.substeps = 1;
  params.clip_to_effort_limits = false;
  BulletSimulator sim(model, params);
  RobotData data;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  double worst_abs = 0.0, worst_rel = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const VectorN q = simtest::randomConfiguration(model, rng);
    const VectorN qd = simtest::randomVelocity(model, rng, trial < 10 ? 0.0 : 0.5);
    VectorN tau;
    for (int i = 0; i < kDof; ++i) tau[i] = 0.3 * model.bodies[i].limits.effort * unit(rng);
    computeAllTerms(model, data, q, qd);
    const VectorN qdd_model = data.M.ldlt().solve(tau - data.C * qd - data.g);

    sim.reset(q, qd);
    RobotCommand command;
    command.tau = tau;
    sim.write(command);
    sim.advance();
    const VectorN qdd_sim = (sim.trueQd() - qd) / params.dt_s;
    const double err = (qdd_sim - qdd_model).cwiseAbs().maxCoeff();
    worst_abs = std::max(worst_abs, err);
    worst_rel = std::max(worst_rel, err / std::max(1.0, qdd_model.cwiseAbs().maxCoeff()));
  }
  std::cout << "[sim] peer qdd: max abs error " << worst_abs << " rad/s^2, max rel error "
            << worst_rel << "\n";
  RecordProperty("qdd_max_abs_error", std::to_string(worst_abs));
  EXPECT_LT(worst_rel, 1e-6);
}

struct EnergyDrift {
  double max_drift_rel = 0.0;    // max |E - E0| / peak kinetic energy
  double final_drift_rel = 0.0;  // (E(T) - E0) / peak kinetic energy
  double peak_kinetic = 0.0;
};

EnergyDrift freeSwingDrift(int substeps, double duration_s) {
  const RobotModel& model = samModel();
  SimParams params;
  params.substeps = substeps;
  // The integrator's drift only: the swing reaches A6's limit at 2.9 s, and a limit stop is
  // inelastic (joint_limit_test.cpp checks that the limits change nothing before it).
  params.joint_position_limits = false;
  BulletSimulator sim(model, params);
  // A mild swing: the arm released 0.1-0.3 rad from hanging straight, the base turning slowly.
  VectorN q0, qd0;
  q0 << 0.0, 0.2, 0.3, 0.2, -0.3, 0.2, 0.3, 0.1;
  qd0 << 0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0;
  sim.reset(q0, qd0);
  RobotData data;
  const double e0 = mechanicalEnergy(model, data, q0, qd0);
  EnergyDrift out;
  std::vector<double> energy;
  const int steps = static_cast<int>(std::lround(duration_s / params.dt_s));
  for (int k = 0; k < steps; ++k) {
    sim.advance();
    const double e = mechanicalEnergy(model, data, sim.trueQ(), sim.trueQd());
    const double kinetic = 0.5 * sim.trueQd().dot(data.M * sim.trueQd());
    out.peak_kinetic = std::max(out.peak_kinetic, kinetic);
    energy.push_back(e - e0);
  }
  for (double d : energy) out.max_drift_rel = std::max(out.max_drift_rel, std::abs(d));
  out.max_drift_rel /= out.peak_kinetic;
  out.final_drift_rel = energy.back() / out.peak_kinetic;
  return out;
}

// Zero torque, no friction, no damping: the total energy of a free 10 s swing, relative to the
// swing's peak kinetic energy (the potential energy's zero is arbitrary), drifts <= 5 %.
TEST(BulletSimulator, FreeSwingConservesEnergyWithDefaultSubsteps) {
  const SimParams defaults;
  const EnergyDrift drift = freeSwingDrift(defaults.substeps, 10.0);
  std::cout << "[sim] energy, substeps " << defaults.substeps << ": max drift "
            << 100.0 * drift.max_drift_rel << " %, final " << 100.0 * drift.final_drift_rel
            << " % of peak kinetic " << drift.peak_kinetic << " J\n";
  RecordProperty("energy_max_drift_percent", std::to_string(100.0 * drift.max_drift_rel));
  EXPECT_GT(drift.peak_kinetic, 0.1);  // it really swings
  EXPECT_LT(drift.max_drift_rel, 0.05);
}

// The drift shrinks with the substep, as a first-order integrator's must.
TEST(BulletSimulator, EnergyDriftShrinksWithSubstep) {
  const EnergyDrift coarse = freeSwingDrift(1, 2.0);
  const EnergyDrift fine = freeSwingDrift(4, 2.0);
  std::cout << "[sim] energy over 2 s: substeps 1 " << 100.0 * coarse.max_drift_rel
            << " %, substeps 4 " << 100.0 * fine.max_drift_rel << " %\n";
  EXPECT_LT(fine.max_drift_rel, 0.5 * coarse.max_drift_rel);
}

// Holds the arm rigid by computed torque on the true model (the test's own controller), given
// the base torque the inner loop will apply, so the base sees the composite inertia M_bb:
// qdd_arm = a_des, qdd_b = (tau_b - h_b - M_ba a_des) / M_bb, tau_arm = M_ab qdd_b + M_aa a_des +
// h_a.
RobotCommand holdArm(const RobotModel& model, RobotData& data, const VectorN& q_hold,
                     const VectorN& q, const VectorN& qd, double tau_base) {
  computeAllTerms(model, data, q, qd);
  const VectorN bias = data.C * qd + data.g;
  VectorN qdd = 400.0 * (q_hold - q) - 40.0 * qd;
  qdd[0] = 0.0;
  qdd[0] = (tau_base - bias[0] - data.M.row(0).dot(qdd)) / data.M(0, 0);
  RobotCommand command;
  command.tau = data.M * qdd + bias;
  command.tau[0] = 0.0;
  return command;
}

double baseLoopTorque(const SimParams& params, double rate_ref, double rate) {
  return std::clamp(params.base_rate_gain_Nms * (rate_ref - rate), -params.base_torque_limit_Nm,
                    params.base_torque_limit_Nm);
}

TEST(BulletSimulator, VelocityModeTracksRateAsFirstOrderLag) {
  const RobotModel& model = samModel();
  SimParams params;
  params.base_mode = BaseMode::kVelocity;
  BulletSimulator sim(model, params);
  ASSERT_EQ(sim.baseMode(), BaseMode::kVelocity);
  const VectorN q0 = bentPose();
  sim.reset(q0);
  RobotData data;
  computeMassMatrix(model, data, q0);
  const double time_constant = data.M(0, 0) / params.base_rate_gain_Nms;
  const double rate_ref = 0.2;  // K_v * 0.2 = 40 Nm, under the 60 Nm limit
  const int steps = static_cast<int>(std::lround(6.0 * time_constant / params.dt_s));
  double worst_model_error = 0.0;
  bool any_saturated = false;
  for (int k = 0; k < steps; ++k) {
    const RobotState s = sim.read();
    RobotCommand command =
        holdArm(model, data, q0, s.q, s.qd, baseLoopTorque(params, rate_ref, s.qd[0]));
    command.base_yaw_rate_ref = rate_ref;
    sim.write(command);
    sim.advance();
    any_saturated = any_saturated || sim.baseRateSaturated();
    const double expected = rate_ref * (1.0 - std::exp(-sim.time() / time_constant));
    worst_model_error = std::max(worst_model_error, std::abs(sim.trueQd()[0] - expected));
  }
  std::cout << "[sim] velocity loop: T = " << time_constant << " s, max deviation from "
            << "first-order response " << worst_model_error / rate_ref * 100.0 << " % of ref\n";
  EXPECT_FALSE(any_saturated);
  EXPECT_LT(worst_model_error, 0.03 * rate_ref);
  EXPECT_NEAR(sim.trueQd()[0], rate_ref, 0.01 * rate_ref);
}

TEST(BulletSimulator, VelocityModeSaturatesAtTorqueLimit) {
  const RobotModel& model = samModel();
  SimParams params;
  params.base_mode = BaseMode::kVelocity;
  BulletSimulator sim(model, params);
  const VectorN q0 = bentPose();
  sim.reset(q0);
  RobotData data;
  computeMassMatrix(model, data, q0);
  const double rate_ref = 2.0;  // K_v * 2 = 400 Nm >> 60 Nm
  for (int k = 0; k < 100; ++k) {
    const RobotState s = sim.read();
    RobotCommand command =
        holdArm(model, data, q0, s.q, s.qd, baseLoopTorque(params, rate_ref, s.qd[0]));
    command.base_yaw_rate_ref = rate_ref;
    command.tau[0] = 1e6;  // ignored in velocity mode
    sim.write(command);
    sim.advance();
    ASSERT_TRUE(sim.baseRateSaturated()) << "step " << k;
    ASSERT_TRUE(sim.read().base_rate_saturated);
    ASSERT_DOUBLE_EQ(sim.appliedTorque()[0], params.base_torque_limit_Nm);
  }
  // Constant torque limit: qd_b(t) = tau_max t / M_bb.
  const double expected = params.base_torque_limit_Nm * sim.time() / data.M(0, 0);
  std::cout << "[sim] saturated base after " << sim.time() << " s: rate " << sim.trueQd()[0]
            << " rad/s, tau_max t / M_bb = " << expected << " rad/s\n";
  EXPECT_NEAR(sim.trueQd()[0], expected, 0.002 * expected);
}

// The yaw axis is vertical and M does not depend on q0, so the yaw momentum p0 = M.row(0) qd
// changes only by the torque applied at the yaw joint: dp0/dt = tau0. Arm torques act on the
// base through their reactions but cannot change p0. Torque mode, tau0 = 0: p0 is conserved;
// velocity mode: p0(t) - p0(0) = integral of the inner loop's torque.
double yawMomentum(const RobotModel& model, RobotData& data, const VectorN& q, const VectorN& qd) {
  computeMassMatrix(model, data, q);
  return data.M.row(0).dot(qd);
}

TEST(BulletSimulator, ArmReactionsActOnTheBaseThroughTheYawMomentum) {
  const RobotModel& model = samModel();
  RobotData data;
  for (BaseMode mode : {BaseMode::kTorque, BaseMode::kVelocity}) {
    SimParams params;
    params.base_mode = mode;
    BulletSimulator sim(model, params);
    sim.reset(bentPose());
    double impulse = 0.0, worst = 0.0, p0_scale = 0.0;
    const double p0_start = yawMomentum(model, data, sim.trueQ(), sim.trueQd());
    for (int k = 0; k < 1000; ++k) {
      RobotCommand command;
      command.tau = computeGravity(model, data, sim.trueQ());
      command.tau[0] = 0.0;
      command.tau[1] += 15.0 * std::sin(6.0 * sim.time());  // A1 swings the arm about z
      command.tau[2] += 10.0 * std::sin(4.0 * sim.time());
      command.base_yaw_rate_ref = 0.0;
      sim.write(command);
      sim.advance();
      if (mode == BaseMode::kVelocity) impulse += sim.appliedTorque()[0] * params.dt_s;
      const double p0 = yawMomentum(model, data, sim.trueQ(), sim.trueQd());
      p0_scale = std::max(p0_scale, std::abs(data.M(0, 1) * sim.trueQd()[1]));
      worst = std::max(worst, std::abs(p0 - p0_start - impulse));
    }
    std::cout << "[sim] yaw momentum balance ("
              << (mode == BaseMode::kTorque ? "torque" : "velocity") << " mode): max error "
              << worst << " Nms, arm's share up to " << p0_scale << " Nms, base rate now "
              << sim.trueQd()[0] << " rad/s\n";
    EXPECT_GT(std::abs(sim.trueQd()[0]), 1e-3);  // the arm's reaction turned the base
    EXPECT_LT(worst, 0.005 * p0_scale);
  }
}

TEST(BulletSimulator, TorqueModeAppliesBaseTorque) {
  // Gravity-free, arm straight: a yaw torque alone gives qdd_b = (M^-1 tau)_b.
  const RobotModel model = gravityFree();
  SimParams params;
  params.dt_s = 1e-4;
  params.substeps = 1;
  BulletSimulator sim(model, params);
  const VectorN q0 = bentPose();
  sim.reset(q0);
  RobotCommand command;
  command.tau[0] = 10.0;
  command.base_yaw_rate_ref = 5.0;  // ignored in torque mode
  sim.write(command);
  sim.advance();
  RobotData data;
  computeMassMatrix(model, data, q0);
  const VectorN qdd = data.M.ldlt().solve(command.tau);
  EXPECT_NEAR(sim.trueQd()[0] / params.dt_s, qdd[0], 1e-9);
  EXPECT_FALSE(sim.baseRateSaturated());
}

// Coulomb friction of the truth: a moving joint feels exactly -F_c; the frictionless simulator
// driven with tau - F_c is its peer. A joint at rest under |tau| < F_c sticks.
TEST(BulletSimulator, CoulombFrictionActsOnTheTruth) {
  const RobotModel model = gravityFree();
  const int joint = 3;  // E1
  const double coulomb = 2.0;
  SimParams with_friction;
  with_friction.coulomb_friction_Nm[joint] = coulomb;
  BulletSimulator rough(model, with_friction);
  BulletSimulator smooth(model, SimParams());
  VectorN qd0 = VectorN::Zero();
  qd0[joint] = 0.5;
  rough.reset(bentPose(), qd0);
  smooth.reset(bentPose(), qd0);
  RobotCommand push, push_minus_friction;
  push.tau[joint] = 5.0;
  push_minus_friction.tau[joint] = 5.0 - coulomb;
  double worst = 0.0;
  for (int k = 0; k < 200; ++k) {
    rough.write(push);
    smooth.write(push_minus_friction);
    rough.advance();
    smooth.advance();
    ASSERT_GT(rough.trueQd()[joint], 0.0);
    worst = std::max(worst, (rough.trueQ() - smooth.trueQ()).cwiseAbs().maxCoeff());
  }
  std::cout << "[sim] Coulomb friction vs tau - F_c peer: max |dq| " << worst << " rad\n";
  EXPECT_GT(rough.trueQd()[joint], 0.6);  // it accelerated
  EXPECT_LT(worst, 1e-9);

  // Stiction: half the friction level from rest does not move the joint.
  rough.reset(bentPose());
  RobotCommand weak;
  weak.tau[joint] = 0.5 * coulomb;
  for (int k = 0; k < 500; ++k) {
    rough.write(weak);
    rough.advance();
  }
  EXPECT_LT(std::abs(rough.trueQd()[joint]), 1e-6);
  EXPECT_LT(std::abs(rough.trueQ()[joint] - bentPose()[joint]), 1e-6);
}

// Viscous friction: with one substep per period, the frictionless simulator driven with
// tau - b qd (qd of the same step) is the peer.
TEST(BulletSimulator, ViscousFrictionActsOnTheTruth) {
  const RobotModel& model = samModel();
  SimParams with_friction;
  with_friction.substeps = 1;
  ModelError error;
  error.viscous_friction = 0.8;
  applyModelErrorFriction(error, with_friction);
  EXPECT_EQ(with_friction.viscous_friction_Nms[0], 0.0);  // the base is not an arm joint
  SimParams plain;
  plain.substeps = 1;
  BulletSimulator rough(model, with_friction);
  BulletSimulator smooth(model, plain);
  rough.reset(bentPose());
  smooth.reset(bentPose());
  for (int k = 0; k < 300; ++k) {
    RobotCommand zero, damped;
    damped.tau = -with_friction.viscous_friction_Nms.cwiseProduct(smooth.trueQd());
    rough.write(zero);
    smooth.write(damped);
    rough.advance();
    smooth.advance();
  }
  EXPECT_GT(smooth.trueQd().cwiseAbs().maxCoeff(), 0.1);  // it falls and swings
  EXPECT_LT((rough.trueQ() - smooth.trueQ()).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(BulletSimulator, ClipsTorquesToEffortLimits) {
  const RobotModel& model = samModel();
  BulletSimulator sim(model, SimParams());
  sim.reset(bentPose());
  RobotCommand command;
  command.tau.setConstant(1e4);
  command.tau[2] = -1e4;
  sim.write(command);
  sim.advance();
  for (int i = 0; i < kDof; ++i) {
    const double limit = model.bodies[i].limits.effort;
    EXPECT_DOUBLE_EQ(std::abs(sim.appliedTorque()[i]), limit) << "joint " << i;
  }
  EXPECT_LT(sim.appliedTorque()[2], 0.0);
}

TEST(BulletSimulator, NonFiniteCommandsAreZeroedAndCounted) {
  const RobotModel& model = samModel();
  BulletSimulator sim(model, SimParams());
  sim.reset(bentPose());
  RobotCommand command;
  command.tau[1] = std::nan("");
  command.tau[4] = std::numeric_limits<double>::infinity();
  sim.write(command);
  sim.advance();
  EXPECT_EQ(sim.nonfiniteCommandCount(), 2);
  EXPECT_TRUE(sim.healthy());
  EXPECT_TRUE(sim.trueQ().allFinite());
  EXPECT_DOUBLE_EQ(sim.appliedTorque()[1], 0.0);
}

TEST(BulletSimulator, ReportsPeriodAndTime) {
  BulletSimulator sim(samModel(), SimParams());
  EXPECT_DOUBLE_EQ(sim.period(), 1e-3);
  for (int k = 0; k < 250; ++k) sim.advance();
  EXPECT_DOUBLE_EQ(sim.time(), 0.25);
  EXPECT_DOUBLE_EQ(sim.read().time_s, 0.25);
  sim.reset(bentPose());
  EXPECT_DOUBLE_EQ(sim.time(), 0.0);
}

TEST(BulletSimulator, RejectsInvalidParams) {
  const RobotModel& model = samModel();
  SimParams bad;
  bad.substeps = 0;
  EXPECT_THROW(BulletSimulator(model, bad), Error);
  bad = SimParams();
  bad.dt_s = -1e-3;
  EXPECT_THROW(BulletSimulator(model, bad), Error);
  bad = SimParams();
  bad.q_noise_std_rad = std::nan("");
  EXPECT_THROW(BulletSimulator(model, bad), Error);
  bad = SimParams();
  bad.coulomb_friction_Nm[2] = -1.0;
  EXPECT_THROW(BulletSimulator(model, bad), Error);
}

}  // namespace
}  // namespace samfov
