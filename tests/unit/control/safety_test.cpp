// Safety of the step function: priority saturation, the non-finite guard, the rank-loss
// fallback, the admittance (21) with anti-windup, and allocation-freedom (counting operator new).

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <limits>
#include <new>
#include <utility>
#include <vector>

#include "control_test_util.hpp"
#include "samfov/control/hierarchical_controller.hpp"
#include "samfov/control/naive_controller.hpp"
#include "samfov/control/setpoint_shaper.hpp"

// Counting operator new and malloc (malloc not under ASan); this is the binary's one includer.
#include "common/counting_allocator.hpp"

namespace samfov {
namespace {

using test::bentConfiguration;
using test::kDeg;
using test::samModel;

RobotState stateAt(const VectorN& q, const VectorN& qd) {
  RobotState s;
  s.q = q;
  s.qd = qd;
  return s;
}

VectorN someVelocity() {
  VectorN qd;
  qd << 0.3, -0.2, 0.1, 0.25, -0.15, 0.2, -0.1, 0.3;
  return qd;
}

TEST(Saturation, LowerPriorityTasksAreScaledFirstAndTheHierarchySurvives) {
  // The off-axis mount, where the yaw task's torque reaches the arm joints (on SAM's URDF
  // Jbar_2 = e_0^T, and clipping could not break anything).
  const RobotModel& model = test::offsetMountModel();
  ControllerGains gains;
  gains.yaw.K_O = 2000.0;  // a large yaw error makes task 2 demand far more than the limits
  HierarchicalController controller(model, gains, BaseMode::kTorque);
  RobotData data;
  const VectorN q = bentConfiguration();
  TaskReferences refs = holdCurrentReferences(model, data, q);
  refs.yaw_d = q[0] + 60.0 * kDeg;
  RobotCommand command;
  const ControlStatus status = controller.step(stateAt(q, VectorN::Zero()), refs, command);
  ASSERT_EQ(status, ControlStatus::kSaturatedScaled);
  const HierarchicalWorkspace& w = controller.workspace();
  const VectorN limits = model.effortLimits();
  EXPECT_TRUE((command.tau.cwiseAbs().array() <= limits.array() * (1 + 1e-12)).all());
  EXPECT_DOUBLE_EQ(w.task_scale[0], 1.0);
  EXPECT_LT(w.task_scale[1], 1.0);
  EXPECT_GT(w.task_scale[1], 0.0);
  EXPECT_EQ(w.task_scale[2], 0.0);
  // Some joint sits at its limit (the scale is the largest feasible one).
  EXPECT_NEAR((command.tau.cwiseAbs().array() / limits.array()).maxCoeff(), 1.0, 1e-9);
  // What remains of the lower tasks still does not accelerate the tool tip: J1 M^-1 tau_2 = 0.
  const VectorN tau_lower = command.tau - w.tau_gravity - w.tau_task[0];
  const Eigen::Matrix<double, 6, kDof> J1 = w.J1;
  EXPECT_LT((J1 * w.M_w_inv * tau_lower).norm() / (J1.norm() * (w.M_w_inv * tau_lower).norm()),
            1e-12);
  // Plain clipping would have broken it.
  VectorN clipped = w.tau_gravity + w.tau_task[0] + w.tau_task[1] + w.tau_task[2];
  for (int j = 0; j < kDof; ++j) clipped[j] = std::clamp(clipped[j], -limits[j], limits[j]);
  const VectorN clipped_lower = clipped - w.tau_gravity - w.tau_task[0];
  EXPECT_GT(
      (J1 * w.M_w_inv * clipped_lower).norm() / (J1.norm() * (w.M_w_inv * clipped_lower).norm()),
      1e-6);
}

TEST(Saturation, JointByJointClippingIsTheLastResort) {
  ControllerGains gains;
  gains.safety.effort_scale = 0.05;  // gravity alone exceeds the limits
  HierarchicalController controller(samModel(), gains, BaseMode::kTorque);
  RobotData data;
  const VectorN q = bentConfiguration();
  const TaskReferences refs = holdCurrentReferences(samModel(), data, q);
  RobotCommand command;
  EXPECT_EQ(controller.step(stateAt(q, VectorN::Zero()), refs, command),
            ControlStatus::kSaturatedClipped);
  const VectorN limits = samModel().effortLimits() * 0.05;
  EXPECT_TRUE((command.tau.cwiseAbs().array() <= limits.array() * (1 + 1e-12)).all());
  EXPECT_EQ(controller.workspace().task_scale[1], 0.0);
}

class SafetyTest : public ::testing::TestWithParam<BaseMode> {};

TEST_P(SafetyTest, NonFiniteInputGivesTheSafeCommand) {
  const RobotModel& model = samModel();
  const ControllerGains gains;
  HierarchicalController controller(model, gains, GetParam());
  NaiveController naive(model, gains, GetParam());
  RobotData data;
  const VectorN q = bentConfiguration();
  const VectorN qd = someVelocity();
  const TaskReferences refs = holdCurrentReferences(model, data, q);
  RobotCommand command;
  // Prime the admittance state so that its reset is visible.
  RobotState primed = stateAt(q, qd);
  controller.reset(primed);
  naive.reset(primed);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const VectorN g = computeGravity(model, data, q);

  // A non-finite reference: gravity at the measured q plus damping.
  TaskReferences bad_refs = refs;
  bad_refs.yaw_rate_d = std::numeric_limits<double>::infinity();
  for (int pass = 0; pass < 2; ++pass) {
    const ControlStatus status = pass == 0 ? controller.step(stateAt(q, qd), bad_refs, command)
                                           : naive.step(stateAt(q, qd), bad_refs, command);
    EXPECT_EQ(status, ControlStatus::kSafeNonFiniteInput);
    VectorN expected = g - gains.safety.safe_damping.cwiseProduct(qd);
    if (GetParam() == BaseMode::kVelocity) expected[0] = 0.0;
    EXPECT_LT((command.tau - expected).norm(), 1e-9);
    EXPECT_EQ(command.base_yaw_rate_ref, 0.0);
  }
  if (GetParam() == BaseMode::kVelocity) {
    EXPECT_EQ(controller.admittanceRate(), 0.0);
    EXPECT_EQ(naive.admittanceRate(), 0.0);
  }

  // A NaN joint angle: the last valid gravity, finite output.
  ASSERT_FALSE(isSafeFallback(controller.step(stateAt(q, qd), refs, command)));
  VectorN q_bad = q;
  q_bad[4] = nan;
  VectorN qd_bad = qd;
  qd_bad[2] = nan;
  EXPECT_EQ(controller.step(stateAt(q_bad, qd_bad), refs, command),
            ControlStatus::kSafeNonFiniteInput);
  EXPECT_TRUE(command.tau.allFinite());
  EXPECT_EQ(command.base_yaw_rate_ref, 0.0);
  EXPECT_EQ(naive.step(stateAt(q_bad, qd_bad), refs, command), ControlStatus::kSafeNonFiniteInput);
  EXPECT_TRUE(command.tau.allFinite());
}

TEST_P(SafetyTest, StraightHangingArmIsARankLossWithTheSafeCommand) {
  const RobotModel& model = samModel();
  const ControllerGains gains;
  HierarchicalController controller(model, gains, GetParam());
  RobotData data;
  const VectorN q = VectorN::Zero();  // straight-hanging arm: J_3^aug singular
  const VectorN qd = someVelocity() * 0.1;
  const TaskReferences refs = holdCurrentReferences(model, data, q);
  RobotCommand command;
  EXPECT_EQ(controller.step(stateAt(q, qd), refs, command), ControlStatus::kSafeRankLoss);
  EXPECT_LT(controller.workspace().conditioning, gains.safety.rank_loss_threshold);
  VectorN expected = computeGravity(model, data, q) - gains.safety.safe_damping.cwiseProduct(qd);
  if (GetParam() == BaseMode::kVelocity) expected[0] = 0.0;
  EXPECT_LT((command.tau - expected).norm(), 1e-9);
  EXPECT_EQ(command.base_yaw_rate_ref, 0.0);
}

TEST(Conditioning, FallsTowardsTheStraightArmAndDampingEngagesBeforeTheFallback) {
  const RobotModel& model = samModel();
  HierarchicalController controller(model, ControllerGains{}, BaseMode::kTorque);
  double previous = 2.0;
  bool saw_damped = false;
  for (double s : {1.0, 0.3, 0.1, 0.03, 0.01, 0.003, 0.001, 0.0001, 0.0}) {
    const ControlStatus status =
        controller.computeDecoupling(bentConfiguration() * s, VectorN::Zero());
    const double c = controller.workspace().conditioning;
    EXPECT_LE(c, previous * 1.0001) << "scale " << s;
    previous = c;
    if (status == ControlStatus::kDampedNearSingular) saw_damped = true;
    if (s == 1.0) {
      EXPECT_EQ(status, ControlStatus::kOk);
      std::printf("conditioning at the default configuration: %.3e\n", c);
    }
    if (s == 0.0) {
      EXPECT_EQ(status, ControlStatus::kSafeRankLoss);
    }
  }
  EXPECT_TRUE(saw_damped);
}

TEST(Admittance, RateReferenceFollowsEquation21WithAntiWindup) {
  const RobotModel& model = samModel();
  ControllerGains gains;
  HierarchicalController controller(model, gains, BaseMode::kVelocity, 1e-3);
  RobotData data;
  const VectorN q = bentConfiguration();
  TaskReferences refs = holdCurrentReferences(model, data, q);
  refs.yaw_d = q[0] + 10.0 * kDeg;  // a yaw error gives a base torque
  VectorN qd = VectorN::Zero();
  qd[0] = 0.02;  // the measured rate; the admittance state drifts away from it below
  RobotState state = stateAt(q, qd);
  controller.reset(state);
  RobotCommand command;
  double rate = controller.admittanceRate();
  for (int k = 0; k < 200; ++k) {
    ASSERT_EQ(controller.step(state, refs, command), ControlStatus::kOk);
    const HierarchicalWorkspace& w = controller.workspace();
    // (21): M_adm qdd_b,des + D_adm qd_b = tau_b with the measured rate qd_b, integrated with
    // the period into qd_b,des.
    const double accel = (w.tau_base - gains.admittance.damping * qd[0]) / gains.admittance.inertia;
    EXPECT_NEAR(w.base_accel_des, accel, 1e-12);
    EXPECT_NEAR(command.base_yaw_rate_ref, rate + 1e-3 * accel, 1e-12);
    // tau_comp cancels M_mb qdd_b,des + C_mb qd_b on the arm rows only.
    VectorN comp = w.data.M.col(0) * accel + w.data.C.col(0) * qd[0];
    comp[0] = 0.0;
    EXPECT_LT((w.tau_comp - comp).norm(), 1e-12);
    rate = command.base_yaw_rate_ref;
  }
  EXPECT_GT(rate, 0.0);  // turning towards the target
  // Anti-windup: a saturated inner loop resets qd_b,des to the measured rate before integrating.
  state.base_rate_saturated = true;
  state.qd[0] = 0.01;
  ASSERT_EQ(controller.step(state, refs, command), ControlStatus::kOk);
  const HierarchicalWorkspace& w = controller.workspace();
  const double accel = (w.tau_base - gains.admittance.damping * 0.01) / gains.admittance.inertia;
  EXPECT_NEAR(command.base_yaw_rate_ref, 0.01 + 1e-3 * accel, 1e-12);
}

using test::allocationsDuring;
using test::kCountsMalloc;

TEST(Allocation, TheCountersSeeAllocations) {
  const auto counts = allocationsDuring([] {
    auto* p = new std::vector<double>(100);
    delete p;
    const Eigen::MatrixXd dynamic = Eigen::MatrixXd::Random(8, 8);  // Eigen: malloc, not new
    EXPECT_GT(dynamic.norm(), 0.0);
  });
  EXPECT_GE(counts.new_calls, 2);
  if (kCountsMalloc) {
    EXPECT_GE(counts.malloc_calls, 3);
  }
}

TEST(Allocation, StepFunctionsDoNotAllocate) {
  const RobotModel& model = samModel();
  HierarchicalController torque(model, ControllerGains{}, BaseMode::kTorque);
  HierarchicalController velocity(model, ControllerGains{}, BaseMode::kVelocity);
  NaiveController naive(model, ControllerGains{}, BaseMode::kVelocity);
  YawReferenceGenerator yaw(model);
  RobotData data;
  const VectorN q = bentConfiguration();
  TaskReferences refs = holdCurrentReferences(model, data, q);
  yaw.reset(q);
  RobotState good = stateAt(q, someVelocity());
  RobotState singular = stateAt(VectorN::Zero(), someVelocity());
  RobotState bad = good;
  bad.q[2] = std::numeric_limits<double>::quiet_NaN();
  // The suspended platform's IMU (tilt compensation) and the observer's contact freeze.
  RobotState tilted = good;
  tilted.imu.valid = true;
  tilted.imu.roll = 0.01;
  tilted.imu.pitch = -0.005;
  tilted.imu.roll_rate = 0.02;
  TaskReferences contact_refs = refs;
  RobotCommand command;
  ControllerGains saturating;
  saturating.safety.effort_scale = 0.05;
  HierarchicalController clipped(model, saturating, BaseMode::kTorque);
  int statuses = 0;
  const auto counts = allocationsDuring([&] {
    for (int k = 0; k < 100; ++k) {
      yaw.setTarget(0.5 + 0.01 * (k % 3), good.q);
      const ShapedReference r = yaw.advance(1e-3);
      refs.yaw_d = r.position;
      refs.yaw_rate_d = r.rate;
      refs.yaw_accel_d = r.accel;
      statuses += static_cast<int>(torque.step(good, refs, command));
      statuses += static_cast<int>(velocity.step(good, refs, command));
      statuses += static_cast<int>(naive.step(good, refs, command));
      statuses += static_cast<int>(torque.step(singular, refs, command));
      statuses += static_cast<int>(velocity.step(bad, refs, command));
      statuses += static_cast<int>(naive.step(bad, refs, command));
      statuses += static_cast<int>(clipped.step(good, refs, command));
      contact_refs.contact = (k % 2) == 0;
      statuses += static_cast<int>(torque.step(tilted, contact_refs, command));
      statuses += static_cast<int>(naive.step(tilted, contact_refs, command));
    }
  });
  EXPECT_EQ(counts.new_calls, 0) << "operator new calls";
  EXPECT_EQ(counts.malloc_calls, 0) << "malloc calls";
  EXPECT_GT(statuses, 0);
}

INSTANTIATE_TEST_SUITE_P(BothBaseModes, SafetyTest,
                         ::testing::Values(BaseMode::kTorque, BaseMode::kVelocity));

}  // namespace
}  // namespace samfov
