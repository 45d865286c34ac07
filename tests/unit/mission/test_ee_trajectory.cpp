#include <gtest/gtest.h>

#include "samfov/core/rotation.hpp"
#include "samfov/mission/ee_trajectory.hpp"

namespace samfov::mission {
namespace {

// Central differences of the pose give the body twist, and of the twist its derivative.
TEST(EeTrajectory, TwistAndAccelerationAreTheDerivativesOfThePose) {
  const Eigen::Isometry3d start =
      makePose(rotationFromRpy(M_PI, 0.1, 0.3), Eigen::Vector3d(0.4, -0.2, 0.9));
  const Eigen::Isometry3d target =
      makePose(rotationFromRpy(2.9, -0.2, 0.8), Eigen::Vector3d(0.5, 0.1, 0.7));
  EeTrajectory path(start);
  path.plan(target, 0.5, 2.0);
  const double h = 1e-5;
  for (double t : {0.7, 1.1, 1.5, 2.2}) {
    TaskReferences r, rp, rm;
    path.evaluate(t, r);
    path.evaluate(t + h, rp);
    path.evaluate(t - h, rm);
    const Eigen::Matrix3d R = r.T_W_Ed.linear();
    const Eigen::Vector3d v_body =
        R.transpose() * (rp.T_W_Ed.translation() - rm.T_W_Ed.translation()) / (2 * h);
    const Eigen::Vector3d w_body =
        thetaUFromRotation(rm.T_W_Ed.linear().transpose() * rp.T_W_Ed.linear()) / (2 * h);
    EXPECT_LT((r.V_d.head<3>() - v_body).norm(), 1e-7) << t;
    EXPECT_LT((r.V_d.tail<3>() - w_body).norm(), 1e-7) << t;
    EXPECT_LT((r.Vdot_d - (rp.V_d - rm.V_d) / (2 * h)).norm(), 1e-5) << t;
  }
}

TEST(EeTrajectory, HoldsBeforeAndRestsAtTheTargetAfter) {
  const Eigen::Isometry3d start =
      makePose(rotationFromRpy(M_PI, 0.0, 0.0), Eigen::Vector3d(0.4, 0.0, 0.9));
  const Eigen::Isometry3d target =
      makePose(rotationFromRpy(M_PI, 0.0, 0.5), Eigen::Vector3d(0.3, 0.1, 0.8));
  EeTrajectory path(start);
  path.plan(target, 1.0, 1.5);
  TaskReferences before, after;
  path.evaluate(0.5, before);
  path.evaluate(3.0, after);
  EXPECT_TRUE(before.T_W_Ed.isApprox(start, 1e-12));
  EXPECT_TRUE(after.T_W_Ed.isApprox(target, 1e-12));
  EXPECT_TRUE(before.V_d.isZero(0.0));
  EXPECT_TRUE(after.V_d.isZero(0.0));
  EXPECT_TRUE(after.Vdot_d.isZero(0.0));
}

TEST(EeTrajectory, WithoutAPlanThePoseIsHeld) {
  const Eigen::Isometry3d start =
      makePose(rotationFromRpy(0.3, 0.2, 0.1), Eigen::Vector3d(1.0, 2.0, 3.0));
  const EeTrajectory path(start);
  TaskReferences r;
  path.evaluate(5.0, r);
  EXPECT_TRUE(r.T_W_Ed.isApprox(start, 1e-12));
  EXPECT_TRUE(r.V_d.isZero(0.0));
}

}  // namespace
}  // namespace samfov::mission
