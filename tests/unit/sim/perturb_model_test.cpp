// perturbModel: it scales and shifts what it says, and nothing else.

#include <gtest/gtest.h>

#include <cmath>

#include "samfov/model/dynamics.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/model_error.hpp"
#include "sim_test_util.hpp"

namespace samfov {
namespace {

TEST(PerturbModel, IdentityErrorKeepsTheModel) {
  const RobotModel& truth = simtest::samModel();
  const RobotModel model = perturbModel(truth, ModelError());
  for (int i = 0; i < kDof; ++i) {
    EXPECT_EQ(model.bodies[i].mass, truth.bodies[i].mass);
    EXPECT_EQ(model.bodies[i].com, truth.bodies[i].com);
    EXPECT_EQ(model.bodies[i].inertia_com, truth.bodies[i].inertia_com);
  }
}

TEST(PerturbModel, ScalesMassAndInertiaIndependently) {
  const RobotModel& truth = simtest::samModel();
  ModelError error;
  error.mass_scale = 1.1;
  error.inertia_scale = 0.8;
  const RobotModel model = perturbModel(truth, error);
  EXPECT_NEAR(model.totalMass(), 1.1 * truth.totalMass(), 1e-12);
  for (int i = 0; i < kDof; ++i) {
    EXPECT_NEAR(model.bodies[i].mass, 1.1 * truth.bodies[i].mass, 1e-12);
    EXPECT_TRUE(model.bodies[i].inertia_com.isApprox(0.8 * truth.bodies[i].inertia_com, 1e-14));
    EXPECT_EQ(model.bodies[i].com, truth.bodies[i].com);
    EXPECT_TRUE(model.bodies[i].T_parent_joint.isApprox(truth.bodies[i].T_parent_joint));
  }
  EXPECT_EQ(model.frames.size(), truth.frames.size());
  // Gravity torques are linear in the masses at fixed COMs: g_model = 1.1 g_truth.
  RobotData data_truth, data_model;
  const VectorN q = simtest::bentPose();
  const VectorN g_truth = computeGravity(truth, data_truth, q);
  const VectorN g_model = computeGravity(model, data_model, q);
  EXPECT_TRUE(g_model.isApprox(1.1 * g_truth, 1e-12));
}

TEST(PerturbModel, ShiftsComByTheFixedVector) {
  const RobotModel& truth = simtest::samModel();
  ModelError error;
  error.com_offset_m = Eigen::Vector3d(0.01, -0.02, 0.005);
  const RobotModel model = perturbModel(truth, error);
  for (int i = 0; i < kDof; ++i) {
    EXPECT_TRUE((model.bodies[i].com - truth.bodies[i].com).isApprox(error.com_offset_m, 1e-12));
    EXPECT_EQ(model.bodies[i].mass, truth.bodies[i].mass);
  }
}

TEST(PerturbModel, RandomComShiftHasTheMagnitudeAndIsSeeded) {
  const RobotModel& truth = simtest::samModel();
  ModelError error;
  error.com_offset_random_m = 0.01;
  error.seed = 3;
  const RobotModel a = perturbModel(truth, error);
  const RobotModel b = perturbModel(truth, error);
  error.seed = 4;
  const RobotModel c = perturbModel(truth, error);
  Eigen::Vector3d mean_direction = Eigen::Vector3d::Zero();
  for (int i = 0; i < kDof; ++i) {
    const Eigen::Vector3d shift = a.bodies[i].com - truth.bodies[i].com;
    EXPECT_NEAR(shift.norm(), 0.01, 1e-12);
    EXPECT_EQ(a.bodies[i].com, b.bodies[i].com);                  // same seed, same model
    EXPECT_GT((c.bodies[i].com - a.bodies[i].com).norm(), 1e-6);  // another seed, another one
    mean_direction += shift / 0.01;
  }
  // Directions differ between bodies (not one shared vector): the mean of 8 unit vectors is short.
  EXPECT_LT(mean_direction.norm() / kDof, 0.9);
}

TEST(PerturbModel, ComShiftChangesGravityTorquesByTheMomentArm) {
  // Shifting body i's COM by delta (body frame) changes g_j, j <= i, by
  // -m_i g_W . (a_j x R_W_i delta) (the moment arm of its weight about joint axis a_j).
  const RobotModel& truth = simtest::samModel();
  ModelError error;
  error.com_offset_m = Eigen::Vector3d(0.01, -0.004, 0.002);
  const RobotModel model = perturbModel(truth, error);
  RobotData d1, d2;
  const VectorN q = simtest::bentPose();
  const VectorN dg = computeGravity(model, d1, q) - computeGravity(truth, d2, q);
  forwardKinematics(truth, d2, q);
  VectorN expected = VectorN::Zero();
  for (int j = 0; j < kDof; ++j) {
    const Eigen::Vector3d a_j = d2.T_W_body[j].linear() * truth.bodies[j].axis;
    for (int i = j; i < kDof; ++i) {
      const Eigen::Vector3d shift_W = d2.T_W_body[i].linear() * error.com_offset_m;
      expected[j] -= truth.bodies[i].mass * truth.gravity_W.dot(a_j.cross(shift_W));
    }
  }
  EXPECT_GT(dg.cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT((dg - expected).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT(std::abs(dg[0]), 1e-9);  // the vertical yaw axis feels no gravity torque
}

}  // namespace
}  // namespace samfov
