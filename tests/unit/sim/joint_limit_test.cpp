// Joint position limits (btMultiBodyJointLimitConstraint from the URDF limits, on by default) and
// the velocity-limit flags of the simulator.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "samfov/model/dynamics.hpp"
#include "samfov/sim/bullet_simulator.hpp"
#include "sim_test_util.hpp"

namespace samfov {
namespace {

using simtest::bentPose;
using simtest::samModel;

constexpr int kJoint = 2;  // A2, limits +-120 deg, 176 Nm

struct LimitRun {
  double max_beyond = 0.0;  // largest excursion past the limit, rad (0 if never past)
  double final_gap = 0.0;   // |q - limit| at the end, rad
  double final_rate = 0.0;  // |qd| at the end, rad/s
  double peak_rate = 0.0;   // largest |qd| on the way, rad/s
  unsigned final_mask = 0;  // positionLimitActiveMask() at the end
};

// Gravity compensation and joint damping on every joint, a PD holding the others at their start,
// and a constant push of `push` Nm on A2 from 0.2 rad inside its limit towards it, for 2 s.
LimitRun driveIntoLimit(bool limits_on, double push) {
  const RobotModel& model = samModel();
  SimParams params;
  params.joint_position_limits = limits_on;
  BulletSimulator sim(model, params);
  const JointLimits& lim = model.bodies[kJoint].limits;
  const double limit = push > 0.0 ? lim.upper : lim.lower;
  VectorN q0 = bentPose();
  q0[kJoint] = limit - std::copysign(0.2, push);
  sim.reset(q0);
  RobotData data;
  RobotCommand command;
  LimitRun run;
  for (int k = 0; k < 2000; ++k) {
    const VectorN& q = sim.trueQ();
    const VectorN& qd = sim.trueQd();
    // The other joints held at q0 (a PD on top of gravity compensation), A2 pushed.
    command.tau = computeGravity(model, data, q) + 50.0 * (q0 - q) - 5.0 * qd;
    command.tau[kJoint] -= 50.0 * (q0[kJoint] - q[kJoint]);
    command.tau[kJoint] += push;
    sim.write(command);
    sim.advance();
    const double beyond = push > 0.0 ? sim.trueQ()[kJoint] - limit : limit - sim.trueQ()[kJoint];
    run.max_beyond = std::max(run.max_beyond, beyond);
    run.peak_rate = std::max(run.peak_rate, std::abs(sim.trueQd()[kJoint]));
  }
  run.final_gap = std::abs(sim.trueQ()[kJoint] - limit);
  run.final_rate = std::abs(sim.trueQd()[kJoint]);
  run.final_mask = sim.positionLimitActiveMask();
  return run;
}

TEST(SimJointLimits, ADrivenJointStopsAtItsLimit) {
  for (const double push : {20.0, -20.0}) {
    const LimitRun run = driveIntoLimit(true, push);
    std::printf(
        "push %+.0f Nm: max past the limit %.3e rad, final gap %.3e rad, final rate %.3e rad/s, "
        "peak rate %.3f rad/s\n",
        push, run.max_beyond, run.final_gap, run.final_rate, run.peak_rate);
    EXPECT_GT(run.peak_rate, 0.3);    // it did arrive with speed
    EXPECT_LT(run.max_beyond, 1e-3);  // stopped at the limit (measured <= 1.5e-4 rad)
    EXPECT_LT(run.final_gap, 1e-4);   // resting on it
    EXPECT_LT(run.final_rate, 1e-3);
    EXPECT_EQ(run.final_mask, 1u << kJoint);  // only A2's constraint pushes
  }
}

TEST(SimJointLimits, WithoutLimitsTheJointPassesThrough) {
  const LimitRun run = driveIntoLimit(false, 20.0);
  EXPECT_GT(run.max_beyond, 0.1);
  EXPECT_EQ(run.final_mask, 0u);
}

TEST(SimJointLimits, AwayFromTheLimitsNoConstraintActs) {
  BulletSimulator sim(samModel(), SimParams());
  sim.reset(bentPose());
  for (int k = 0; k < 500; ++k) {
    sim.advance();  // zero torque: the arm swings under gravity from a pose inside its limits
    ASSERT_EQ(sim.positionLimitActiveMask(), 0u) << "period " << k;
  }
}

// The free swing of the energy test (zero torque, no friction): with and without the limits the
// motion is identical until a joint first reaches a limit; the limit then takes energy out (an
// inelastic stop, restitution 0), which is why the energy test runs without limits.
TEST(SimJointLimits, LimitsLeaveTheFreeSwingUntouchedUntilTheFirstStop) {
  const RobotModel& model = samModel();
  SimParams with, without;
  without.joint_position_limits = false;
  BulletSimulator a(model, with), b(model, without);
  VectorN q0, qd0;
  q0 << 0.0, 0.2, 0.3, 0.2, -0.3, 0.2, 0.3, 0.1;
  qd0 << 0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0;
  a.reset(q0, qd0);
  b.reset(q0, qd0);
  RobotData data;
  const double e0 = mechanicalEnergy(model, data, q0, qd0);
  int first_stop = -1;
  double max_diff = 0.0;
  for (int k = 0; k < 10000 && first_stop < 0; ++k) {
    a.advance();
    b.advance();
    if (a.positionLimitActiveMask() != 0) {
      first_stop = k;
      break;
    }
    max_diff = std::max({max_diff, (a.trueQ() - b.trueQ()).cwiseAbs().maxCoeff(),
                         (a.trueQd() - b.trueQd()).cwiseAbs().maxCoeff()});
  }
  const double e_a = mechanicalEnergy(model, data, a.trueQ(), a.trueQd());
  std::printf(
      "free swing: first limit stop at t = %.3f s (mask 0x%x), max state difference before it "
      "%.3e, energy change at the stop %.3e J\n",
      first_stop * 1e-3, a.positionLimitActiveMask(), max_diff, e_a - e0);
  EXPECT_EQ(max_diff, 0.0);  // the limit rows add no impulse away from the limits
  if (first_stop >= 0) {
    const VectorN& q = a.trueQ();
    unsigned near = 0;
    for (int i = 0; i < kDof; ++i) {
      const JointLimits& lim = model.bodies[i].limits;
      if (q[i] > lim.upper - 0.01 || q[i] < lim.lower + 0.01) near |= 1u << i;
    }
    EXPECT_EQ(near & a.positionLimitActiveMask(), a.positionLimitActiveMask());
  }
}

TEST(SimJointLimits, VelocityLimitViolationsAreFlaggedAndCounted) {
  RobotModel model = samModel();
  model.gravity_W.setZero();
  BulletSimulator sim(model, SimParams());
  constexpr int kWrist = 7;  // A6: 38 Nm on a tiny inertia, limit 184 deg/s
  const double limit = model.bodies[kWrist].limits.velocity;
  RobotCommand command;
  command.tau[kWrist] = 38.0;
  sim.reset(bentPose());
  sim.write(command);
  long over = 0, wrist_over = 0;
  for (int k = 0; k < 200; ++k) {
    sim.advance();
    unsigned mask = 0;
    for (int i = 0; i < kDof; ++i) {
      if (std::abs(sim.trueQd()[i]) > model.bodies[i].limits.velocity) mask |= 1u << i;
    }
    if (mask != 0) ++over;
    if (mask >> kWrist & 1u) ++wrist_over;
    EXPECT_EQ(sim.velocityLimitExceededMask(), mask) << "period " << k;
  }
  std::printf("38 Nm on A6 (limit %.2f rad/s): over the limit in %ld of 200 periods (A6: %ld)\n",
              limit, over, wrist_over);
  EXPECT_GT(wrist_over, 0);
  EXPECT_EQ(sim.velocityLimitExceededCount(), over);
  sim.reset(bentPose());
  EXPECT_EQ(sim.velocityLimitExceededCount(), 0);
  EXPECT_EQ(sim.velocityLimitExceededMask(), 0u);
}

}  // namespace
}  // namespace samfov
