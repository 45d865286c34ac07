// solveFramePoseIk: round trips through forward kinematics, locked joints, limits, the yaw
// self-motion of the default start configuration, and bad input.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "model_test_util.hpp"
#include "samfov/model/dynamics.hpp"
#include "samfov/model/inverse_kinematics.hpp"
#include "samfov/model/kinematics.hpp"

namespace samfov {
namespace {

constexpr double kDeg = M_PI / 180.0;

VectorN defaultStart() {
  VectorN q;
  q << 0, 0, -16.2, 0, 68.3, 0, 84.5, 0;
  return q * kDeg;
}

double poseError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm() +
         Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

TEST(InverseKinematics, RecoversPosesOfRandomConfigurations) {
  const RobotModel& model = test::samModel();
  RobotData data;
  std::mt19937 rng(7);
  std::normal_distribution<double> perturb(0.0, 0.15);
  IkOptions options;
  int converged = 0, trials = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    VectorN q_true = test::randomConfiguration(model, rng) * 0.8;  // keep clear of the margins
    forwardKinematics(model, data, q_true);
    const Eigen::Isometry3d target = framePose(model, data, model.ee_frame);
    VectorN q_init = q_true;
    for (int i = 0; i < kDof; ++i) q_init[i] += perturb(rng);
    const IkResult r = solveFramePoseIk(model, data, model.ee_frame, target, q_init, options);
    ++trials;
    if (r.status != IkStatus::kConverged) continue;
    ++converged;
    forwardKinematics(model, data, r.q);
    worst = std::max(worst, poseError(framePose(model, data, model.ee_frame), target));
    for (int i = 0; i < kDof; ++i) {
      EXPECT_GE(r.q[i], model.bodies[i].limits.lower + options.limit_margin_rad - 1e-12);
      EXPECT_LE(r.q[i], model.bodies[i].limits.upper - options.limit_margin_rad + 1e-12);
    }
  }
  std::printf("[figures] IK converged %d/%d, worst pose error %.3g\n", converged, trials, worst);
  EXPECT_GE(converged, 190);  // a few starts land near singular or limit-blocked branches
  EXPECT_LT(worst, 1e-9);
}

TEST(InverseKinematics, LockedJointsKeepTheirValue) {
  const RobotModel& model = test::samModel();
  RobotData data;
  VectorN q = defaultStart();
  q[2] += 0.2;
  q[5] -= 0.3;
  forwardKinematics(model, data, q);
  const Eigen::Isometry3d target = framePose(model, data, model.ee_frame);
  IkOptions options;
  options.locked[0] = options.locked[3] = true;
  VectorN q_init = defaultStart();
  q_init[0] = 0.1;
  q_init[3] = -0.2;
  const IkResult r = solveFramePoseIk(model, data, model.ee_frame, target, q_init, options);
  ASSERT_EQ(r.status, IkStatus::kConverged);
  EXPECT_EQ(r.q[0], 0.1);
  EXPECT_EQ(r.q[3], -0.2);
}

// The secondary task's self-motion: for a base yaw psi the arm can keep the tool tip where the
// default start holds it, over the whole range the scenarios and the FoV search use, with the
// arm Jacobian well conditioned (the default mount is chosen for this).
TEST(InverseKinematics, DefaultStartKeepsTheToolTipOverTheYawRange) {
  const RobotModel& model = test::samModel();
  RobotData data;
  forwardKinematics(model, data, defaultStart());
  const Eigen::Isometry3d T_W_E = framePose(model, data, model.ee_frame);
  EXPECT_NEAR(T_W_E.translation().x(), 0.35, 1e-3);
  EXPECT_NEAR(T_W_E.translation().z(), 0.37, 1e-3);
  EXPECT_LT(Eigen::AngleAxisd(T_W_E.linear() *
                              Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix())
                .angle(),
            1e-6)
      << "the peg should point straight down";
  IkOptions options;
  options.locked[0] = true;
  VectorN q = defaultStart();
  double worst_sigma = 1e9;
  for (double yaw_deg = 0; yaw_deg <= 150; yaw_deg += 10) {
    q[0] = yaw_deg * kDeg;
    const IkResult r = solveFramePoseIk(model, data, model.ee_frame, T_W_E, q, options);
    ASSERT_EQ(r.status, IkStatus::kConverged) << "yaw " << yaw_deg;
    q = r.q;
    forwardKinematics(model, data, q);
    EXPECT_LT(poseError(framePose(model, data, model.ee_frame), T_W_E), 1e-9);
    Matrix6N J;
    frameBodyJacobian(model, data, model.ee_frame, J);
    // Smallest singular value of the arm's 6x7 Jacobian, from the eigenvalues of J J^T.
    const Eigen::Matrix<double, 6, 7> J_arm = J.rightCols<7>();
    const Eigen::SelfAdjointEigenSolver<Matrix6> eig(J_arm * J_arm.transpose());
    worst_sigma = std::min(worst_sigma, std::sqrt(eig.eigenvalues().minCoeff()));
  }
  std::printf("[figures] yaw 0..150 deg with the tool tip held: smallest arm singular value %.3f\n",
              worst_sigma);
  EXPECT_GT(worst_sigma, 0.1);
}

// Why the default mount is off the yaw axis: a base torque accelerates the tool tip unless the
// arm compensates (J1 M^-1 e_0 != 0); with A1 on the axis it would be zero identically.
TEST(InverseKinematics, OffAxisMountCouplesTheYawToTheToolTip) {
  const RobotModel& model = test::samModel();
  RobotData data;
  VectorN q = defaultStart();
  q[0] = 30 * kDeg;
  q[1] = 13 * kDeg;
  forwardKinematics(model, data, q);
  Matrix6N J;
  frameBodyJacobian(model, data, model.ee_frame, J);
  const MatrixN M = computeMassMatrix(model, data, q);
  const Vector6 a = J * M.ldlt().solve(VectorN::Unit(0));
  EXPECT_GT(a.head<3>().norm(), 1e-4) << "m/s^2 per Nm";
  const Eigen::Vector3d p_W_A = framePose(model, data, model.arm_base_frame).translation();
  EXPECT_NEAR(std::hypot(p_W_A.x(), p_W_A.y()), 0.15, 1e-12);
}

TEST(InverseKinematics, UnreachableAndNonFiniteTargetsReportAStatus) {
  const RobotModel& model = test::samModel();
  RobotData data;
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() << 3.0, 0.0, 0.0;
  IkOptions options;
  options.max_iterations = 50;
  const IkResult r = solveFramePoseIk(model, data, model.ee_frame, far, defaultStart(), options);
  EXPECT_EQ(r.status, IkStatus::kMaxIterations);
  EXPECT_TRUE(r.q.allFinite());
  EXPECT_GT(r.position_error_m, 1.0);
  VectorN bad = defaultStart();
  bad[4] = std::nan("");
  EXPECT_EQ(solveFramePoseIk(model, data, model.ee_frame, far, bad).status, IkStatus::kNonFinite);
  EXPECT_EQ(solveFramePoseIk(model, data, -1, far, defaultStart()).status, IkStatus::kNonFinite);
}

}  // namespace
}  // namespace samfov
