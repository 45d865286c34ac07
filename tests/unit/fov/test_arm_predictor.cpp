// The arm predictor against independent facts: it holds the tool pose, it follows the task-2
// column of the controller's own Jbar^-1 (an independent implementation of the same flow), it
// is reversible along its branch, and it stops at the joint limits.
#include <gtest/gtest.h>

#include <random>

#include "fov_test_util.hpp"
#include "samfov/control/controller_gains.hpp"
#include "samfov/control/hierarchical_controller.hpp"
#include "samfov/fov/arm_predictor.hpp"
#include "samfov/model/kinematics.hpp"

namespace samfov::fov {
namespace {

Eigen::Isometry3d toolPose(const RobotModel& model, const VectorN& q) {
  RobotData data;
  forwardKinematics(model, data, q);
  return framePose(model, data, model.ee_frame);
}

TEST(ArmPredictor, HoldsTheToolTipOverTheFollowableYawRange) {
  const RobotModel& model = test::samModel();
  ArmPredictor predictor(model);
  predictor.reset(test::startQ());
  const Eigen::Isometry3d T0 = toolPose(model, test::startQ());
  for (double psi_deg : {-50.0, -20.0, 10.0, 45.0, 90.0, 130.0}) {
    const ArmPrediction p = predictor.predict(test::deg(psi_deg));
    ASSERT_TRUE(p.ok()) << psi_deg << " " << toString(p.status);
    EXPECT_NEAR(p.q[0], test::deg(psi_deg), 1e-15);
    const Eigen::Isometry3d T = toolPose(model, p.q);
    EXPECT_LT((T.translation() - T0.translation()).norm(), 1e-9) << psi_deg;
    EXPECT_LT(Eigen::AngleAxisd(T.linear().transpose() * T0.linear()).angle(), 1e-9) << psi_deg;
  }
}

// The controller's desired self-motion for a yaw rate: V1 = 0 and V3 = qd[E1] = 0, built from
// its own decoupling (Jbar^-1 columns of tasks 2 and 3, an independent implementation): the
// task-2 column plus the task-3 column that cancels its E1 rate.
TEST(ArmPredictor, FlowIsTheControllersDesiredSelfMotion) {
  const RobotModel& model = test::samModel();
  for (BaseMode mode : {BaseMode::kTorque, BaseMode::kVelocity}) {
    HierarchicalController controller(model, ControllerGains{}, mode);
    ArmPredictor predictor(model);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-0.3, 0.3);
    for (int trial = 0; trial < 20; ++trial) {
      VectorN q = test::startQ();
      for (int i = 0; i < kDof; ++i) q[i] += u(rng);
      ASSERT_EQ(controller.computeDecoupling(q, VectorN::Zero()), ControlStatus::kOk);
      const VectorN c2 = controller.workspace().Jbar_inv.col(kTask2Row);
      const VectorN c3 = controller.workspace().Jbar_inv.col(kTask3Row);
      VectorN expected = c2 - c3 * (c2[kElbowJoint] / c3[kElbowJoint]);
      expected /= expected[0];
      VectorN flow;
      ASSERT_TRUE(predictor.flowDirection(q, &flow));
      EXPECT_LT((flow - expected).cwiseAbs().maxCoeff(), 1e-8)
          << "mode " << static_cast<int>(mode) << " trial " << trial;
      EXPECT_EQ(flow[kElbowJoint], 0.0);
    }
  }
}

TEST(ArmPredictor, ContinuationIsReversibleAndStepIndependent) {
  const RobotModel& model = test::samModel();
  ArmPredictor coarse(model);
  ArmPredictorOptions fine_options;
  fine_options.max_step_rad = test::deg(0.5);
  ArmPredictor fine(model, fine_options);
  coarse.reset(test::startQ());
  fine.reset(test::startQ());
  const ArmPrediction there = coarse.predict(test::deg(100));
  ASSERT_TRUE(there.ok());
  const ArmPrediction reference = fine.predict(test::deg(100));
  ASSERT_TRUE(reference.ok());
  // RK4 at the default 10.5 deg against 0.5 deg steps: the self-motion the flow picks is step
  // independent (measured 3.1e-4 rad over 100 deg).
  EXPECT_LT((there.q - reference.q).cwiseAbs().maxCoeff(), 1e-3);
  const ArmPrediction back = coarse.predictFrom(there.q, 0.0);
  ASSERT_TRUE(back.ok());
  EXPECT_LT((back.q - test::startQ()).cwiseAbs().maxCoeff(), 1e-3);  // measured 2.4e-4
}

TEST(ArmPredictor, AYawTheArmCannotFollowIsInfeasible) {
  const RobotModel& model = test::samModel();
  ArmPredictor predictor(model);
  // Beyond the base joint's own limits (+-3.14159 rad).
  predictor.reset(test::startQ());
  EXPECT_EQ(predictor.predict(M_PI).status, PredictionStatus::kJointLimit);
  EXPECT_EQ(predictor.predict(-M_PI).status, PredictionStatus::kJointLimit);
  // A1 near its upper limit (170 deg): A1 turns with a positive yaw here (the flow, measured
  // from the start: +9.5 deg of A1 at +60 deg of yaw), so a turn one way is infeasible and
  // the other way is not.
  VectorN q = test::startQ();
  q[1] = test::deg(162);
  predictor.reset(q);
  const ArmPrediction up = predictor.predict(q[0] + test::deg(90));
  EXPECT_EQ(up.status, PredictionStatus::kJointLimit);
  EXPECT_GT(up.q[1], test::deg(167));  // stopped at the limit minus the margin
  EXPECT_TRUE(predictor.predict(q[0] - test::deg(30)).ok());
  VectorN bad = test::startQ();
  bad[2] = std::nan("");
  EXPECT_EQ(predictor.predictFrom(bad, 0.1).status, PredictionStatus::kNonFinite);
}

}  // namespace
}  // namespace samfov::fov
