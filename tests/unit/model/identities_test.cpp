// Identities of the rigid-body algorithms (docs/architecture.md, Dynamics): properties that hold
// for any correct implementation, checked at random states and by finite differences.
#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <fstream>
#include <random>
#include <sstream>

#include "samfov/core/rotation.hpp"
#include "samfov/model/dynamics.hpp"
#include "samfov/model/kinematics.hpp"
#include "unit/model/model_test_util.hpp"

namespace samfov {
namespace {

constexpr int kStates = 50;

class IdentitiesTest : public ::testing::Test {
 protected:
  const RobotModel& model = test::samModel();
  RobotData data;
  std::mt19937 rng{42};

  MatrixN massMatrix(const VectorN& q) { return computeMassMatrix(model, data, q); }
  MatrixN coriolis(const VectorN& q, const VectorN& qd) {
    return computeCoriolisMatrix(model, data, q, qd);
  }
  Matrix6N bodyJacobian(const VectorN& q, int frame) {
    forwardKinematics(model, data, q);
    Matrix6N J;
    frameBodyJacobian(model, data, frame, J);
    return J;
  }
};

TEST_F(IdentitiesTest, MassMatrixIsSymmetricPositiveDefinite) {
  double min_eig = 1e300;
  for (int s = 0; s < kStates; ++s) {
    const MatrixN M = massMatrix(test::randomConfiguration(model, rng));
    EXPECT_LT((M - M.transpose()).cwiseAbs().maxCoeff(), 1e-14);
    const Eigen::SelfAdjointEigenSolver<MatrixN> eig(M);
    min_eig = std::min(min_eig, eig.eigenvalues().minCoeff());
    EXPECT_EQ(Eigen::LLT<MatrixN>(M).info(), Eigen::Success);
  }
  EXPECT_GT(min_eig, 1e-6);
}

TEST_F(IdentitiesTest, MassMatrixDerivativeIsCPlusCTranspose) {
  // (M(q + h qd) - M(q - h qd)) / 2h = Mdot + O(h^2).
  const double h = 1e-5;
  double worst = 0.0;
  for (int s = 0; s < kStates; ++s) {
    const VectorN q = test::randomConfiguration(model, rng);
    const VectorN qd = test::randomVelocity(model, rng);
    const MatrixN Mdot = (massMatrix(q + h * qd) - massMatrix(q - h * qd)) / (2.0 * h);
    const MatrixN C = coriolis(q, qd);
    const double scale = 1.0 + Mdot.cwiseAbs().maxCoeff();
    worst = std::max(worst, (Mdot - C - C.transpose()).cwiseAbs().maxCoeff() / scale);
    // Skew symmetry of Mdot - 2C (passivity).
    const MatrixN N = Mdot - 2.0 * C;
    EXPECT_LT((N + N.transpose()).cwiseAbs().maxCoeff(), 1e-7 * scale);
  }
  EXPECT_LT(worst, 1e-8);
}

TEST_F(IdentitiesTest, CoriolisVanishesAtRest) {
  for (int s = 0; s < kStates; ++s) {
    const MatrixN C = coriolis(test::randomConfiguration(model, rng), VectorN::Zero());
    EXPECT_EQ(C.cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST_F(IdentitiesTest, CoriolisTimesRateIsRneaWithoutAccelerationMinusGravity) {
  for (int s = 0; s < kStates; ++s) {
    const VectorN q = test::randomConfiguration(model, rng);
    const VectorN qd = test::randomVelocity(model, rng);
    const VectorN Cqd = coriolis(q, qd) * qd;
    const VectorN g = computeGravity(model, data, q);
    const VectorN tau = rnea(model, data, q, qd, VectorN::Zero());
    EXPECT_LT((Cqd - (tau - g)).cwiseAbs().maxCoeff(), 1e-11);
    // rnea at rest equals the gravity torques of the composite-inertia pass.
    EXPECT_LT((rnea(model, data, q, VectorN::Zero(), VectorN::Zero()) - g).cwiseAbs().maxCoeff(),
              1e-11);
  }
}

TEST_F(IdentitiesTest, RneaIsLinearInAccelerationWithMassMatrix) {
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int s = 0; s < kStates; ++s) {
    const VectorN q = test::randomConfiguration(model, rng);
    const VectorN qd = test::randomVelocity(model, rng);
    VectorN qdd;
    for (int i = 0; i < kDof; ++i) qdd[i] = u(rng);
    const VectorN tau0 = rnea(model, data, q, qd, VectorN::Zero());
    const VectorN tau = rnea(model, data, q, qd, qdd);
    EXPECT_LT((tau - tau0 - massMatrix(q) * qdd).cwiseAbs().maxCoeff(), 1e-11);
  }
}

TEST_F(IdentitiesTest, CoriolisIsHalfTheRateDerivativeOfCoriolisTimesRate) {
  // C qd is quadratic in qd, so d(C qd)/d(qd) = C + (dC/dqd) qd = 2C for the Christoffel C.
  // A central difference of a quadratic is exact up to rounding.
  const double h = 1e-4;
  for (int s = 0; s < kStates; ++s) {
    const VectorN q = test::randomConfiguration(model, rng);
    const VectorN qd = test::randomVelocity(model, rng);
    MatrixN dCqd;
    for (int j = 0; j < kDof; ++j) {
      const VectorN e = VectorN::Unit(j) * h;
      dCqd.col(j) = (coriolis(q, qd + e) * (qd + e) - coriolis(q, qd - e) * (qd - e)) / (2.0 * h);
    }
    const MatrixN C = coriolis(q, qd);
    EXPECT_LT((C - 0.5 * dCqd).cwiseAbs().maxCoeff(), 1e-8 * (1.0 + C.cwiseAbs().maxCoeff()));
  }
}

TEST_F(IdentitiesTest, ComputeAllTermsEqualsTheSeparateAlgorithms) {
  for (int s = 0; s < kStates; ++s) {
    const VectorN q = test::randomConfiguration(model, rng);
    const VectorN qd = test::randomVelocity(model, rng);
    const MatrixN M = massMatrix(q);
    const MatrixN C = coriolis(q, qd);
    const VectorN g = computeGravity(model, data, q);
    RobotData all;
    computeAllTerms(model, all, q, qd);
    EXPECT_LT((all.M - M).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LT((all.C - C).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LT((all.g - g).cwiseAbs().maxCoeff(), 1e-13);
  }
}

TEST_F(IdentitiesTest, EnergyRateEqualsPowerOfTheJointTorques) {
  // Along q(t) = q + t qd + t^2/2 qdd, dE/dt = qd^T tau with tau = rnea(q, qd, qdd).
  const double h = 1e-5;
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int s = 0; s < kStates; ++s) {
    const VectorN q = test::randomConfiguration(model, rng);
    const VectorN qd = test::randomVelocity(model, rng);
    VectorN qdd;
    for (int i = 0; i < kDof; ++i) qdd[i] = u(rng);
    const double power = qd.dot(rnea(model, data, q, qd, qdd));
    const auto energy = [&](double t) {
      return mechanicalEnergy(model, data, q + t * qd + 0.5 * t * t * qdd, qd + t * qdd);
    };
    const double dE = (energy(h) - energy(-h)) / (2.0 * h);
    EXPECT_NEAR(dE, power, 1e-6 * (1.0 + std::abs(power)));
  }
}

TEST_F(IdentitiesTest, BodyJacobianIsTheDerivativeOfThePose) {
  // Column j of the body Jacobian: [R^T dp/dq_j; vee(R^T dR/dq_j)].
  const double h = 1e-6;
  for (int s = 0; s < kStates; ++s) {
    const VectorN q = test::randomConfiguration(model, rng);
    const Matrix6N J = bodyJacobian(q, model.ee_frame);
    forwardKinematics(model, data, q);
    const Eigen::Isometry3d T = framePose(model, data, model.ee_frame);
    for (int j = 0; j < kDof; ++j) {
      forwardKinematics(model, data, q + h * VectorN::Unit(j));
      const Eigen::Isometry3d Tp = framePose(model, data, model.ee_frame);
      forwardKinematics(model, data, q - h * VectorN::Unit(j));
      const Eigen::Isometry3d Tm = framePose(model, data, model.ee_frame);
      const Eigen::Vector3d v =
          T.linear().transpose() * (Tp.translation() - Tm.translation()) / (2.0 * h);
      const Eigen::Matrix3d W = T.linear().transpose() * (Tp.linear() - Tm.linear()) / (2.0 * h);
      const Eigen::Vector3d w(W(2, 1), W(0, 2), W(1, 0));
      EXPECT_LT((J.col(j).head<3>() - v).cwiseAbs().maxCoeff(), 1e-8);
      EXPECT_LT((J.col(j).tail<3>() - w).cwiseAbs().maxCoeff(), 1e-8);
    }
  }
}

TEST_F(IdentitiesTest, JacobianDerivativeIsTheFiniteDifferenceAlongQd) {
  const double h = 1e-6;
  for (const int frame : {model.ee_frame, model.flange_frame, model.cam1_frame,
                          model.platform_frame, model.cam0_frame}) {
    for (int s = 0; s < kStates; ++s) {
      const VectorN q = test::randomConfiguration(model, rng);
      const VectorN qd = test::randomVelocity(model, rng);
      const Matrix6N Jdot_fd =
          (bodyJacobian(q + h * qd, frame) - bodyJacobian(q - h * qd, frame)) / (2.0 * h);
      forwardKinematics(model, data, q, qd);
      Matrix6N Jdot;
      frameBodyJacobianDot(model, data, frame, Jdot);
      EXPECT_LT((Jdot - Jdot_fd).cwiseAbs().maxCoeff(), 1e-7) << model.frames[frame].name;
      // The body twist is J qd.
      Matrix6N J;
      frameBodyJacobian(model, data, frame, J);
      EXPECT_LT((frameBodyTwist(model, data, frame) - J * qd).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

// ---- FK composes with the URDF's joint origins
// ---------------------------------------------------

struct UrdfChainFixture : IdentitiesTest {
  urdf::ModelInterfaceSharedPtr urdf;
  void SetUp() override {
    std::ifstream in(test::samUrdfPath());
    std::stringstream text;
    text << in.rdbuf();
    urdf = urdf::parseURDF(text.str());
    ASSERT_TRUE(urdf);
  }
  static Eigen::Isometry3d origin(const urdf::Joint& joint) {
    const urdf::Pose& p = joint.parent_to_joint_origin_transform;
    double x, y, z, w;
    p.rotation.getQuaternion(x, y, z, w);
    return makePose(Eigen::Quaterniond(w, x, y, z).toRotationMatrix(),
                    Eigen::Vector3d(p.position.x, p.position.y, p.position.z));
  }
  // T_root_link by multiplying every joint's origin (and its rotation for revolute joints), with
  // joint angles taken in the order the revolute joints appear from the root.
  Eigen::Isometry3d composed(const std::string& link_name, const VectorN& q) const {
    std::vector<urdf::JointSharedPtr> joints;
    for (urdf::LinkConstSharedPtr link = urdf->getLink(link_name); link->parent_joint;
         link = link->getParent()) {
      joints.push_back(link->parent_joint);
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    int k = 0;
    for (auto it = joints.rbegin(); it != joints.rend(); ++it) {
      T = T * origin(**it);
      if ((*it)->type == urdf::Joint::REVOLUTE) {
        const Eigen::Vector3d axis((*it)->axis.x, (*it)->axis.y, (*it)->axis.z);
        T.rotate(Eigen::AngleAxisd(q[k++], axis.normalized()));
      }
    }
    return T;
  }
};

TEST_F(UrdfChainFixture, ForwardKinematicsComposesTheUrdfOrigins) {
  for (int s = 0; s < 20; ++s) {
    const VectorN q = s == 0 ? VectorN::Zero().eval() : test::randomConfiguration(model, rng);
    forwardKinematics(model, data, q);
    for (const Frame& frame : model.frames) {
      const Eigen::Isometry3d T = framePose(model, data, model.findFrame(frame.name));
      EXPECT_LT((T.matrix() - composed(frame.name, q).matrix()).cwiseAbs().maxCoeff(), 1e-12)
          << frame.name;
    }
  }
}

TEST_F(IdentitiesTest, ToolTipAtZeroIsStraightBelowTheSuspension) {
  // At q = 0 the arm hangs straight below its mount, 0.15 m off the yaw axis: the tip is at
  // x = -0.15 m, 1.6 - 0.30 - 0.11 - 0.2005 - 0.2 - 0.2 - 0.2 - 0.19 - 0.078 - 0.12 = 0.0015 m
  // above the floor, tool z pointing down.
  forwardKinematics(model, data, VectorN::Zero());
  const Eigen::Isometry3d T_W_E = framePose(model, data, model.ee_frame);
  EXPECT_LT((T_W_E.translation() - Eigen::Vector3d(-0.15, 0, 0.0015)).norm(), 1e-9);
  EXPECT_LT((T_W_E.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-9);
  // Yawing the base turns the whole arm about W's z axis.
  VectorN q = VectorN::Zero();
  q[0] = 0.7;
  forwardKinematics(model, data, q);
  const Eigen::Isometry3d T_yawed = framePose(model, data, model.ee_frame);
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_LT((T_yawed.linear() - Rz * T_W_E.linear()).norm(), 1e-12);
}

TEST_F(IdentitiesTest, CamerasAreMountedAsDocumented) {
  ASSERT_GE(model.cam0_frame, 0);
  ASSERT_GE(model.cam1_frame, 0);
  EXPECT_EQ(model.frames[model.cam0_frame].body, 0);  // cam0 turns with the yaw joint
  EXPECT_EQ(model.frames[model.cam1_frame].body, kDof - 1);
  std::mt19937 local(7);
  for (int s = 0; s < 10; ++s) {
    const VectorN q = test::randomConfiguration(model, local);
    forwardKinematics(model, data, q);
    const Eigen::Isometry3d T_W_B = framePose(model, data, model.platform_frame);
    const Eigen::Isometry3d T_W_C0 = framePose(model, data, model.cam0_frame);
    const Eigen::Isometry3d T_B_C0 = T_W_B.inverse() * T_W_C0;
    // APIS.md: T_B_C of cam0 = xyz 0.40 0 -0.05, rpy -2.83188970904734 0 1.5707963267949.
    const Eigen::Isometry3d expected_B_C0 =
        makePose(rotationFromRpy(-2.83188970904734, 0.0, 1.5707963267949), {0.40, 0.0, -0.05});
    EXPECT_LT((T_B_C0.matrix() - expected_B_C0.matrix()).cwiseAbs().maxCoeff(), 1e-12);
    // Its optical axis passes through the yaw axis 1.3 m below the platform.
    const Eigen::Vector3d target_B(0.0, 0.0, -1.3);
    const Eigen::Vector3d to_target = (target_B - T_B_C0.translation()).normalized();
    EXPECT_GT(to_target.dot(T_B_C0.linear().col(2)), 1.0 - 1e-9);
    EXPECT_LT(T_W_C0.linear().col(2).z(), -0.9);  // looking down
    // cam1 on the flange: xyz 0.06 0 0.02, tilted 10 deg towards the tool axis.
    const Eigen::Isometry3d T_W_F = framePose(model, data, model.flange_frame);
    const Eigen::Isometry3d T_F_C1 = T_W_F.inverse() * framePose(model, data, model.cam1_frame);
    EXPECT_LT((T_F_C1.translation() - Eigen::Vector3d(0.06, 0, 0.02)).norm(), 1e-12);
    const Eigen::Vector3d z_C1 = T_F_C1.linear().col(2);
    EXPECT_NEAR(std::acos(z_C1.z()), 0.174533, 1e-9);
    EXPECT_LT(z_C1.x(), 0.0);
  }
}

TEST_F(IdentitiesTest, LumpedInertiaKeepsTheTotalMass) {
  // Moving bodies: platform 25 + cam0 0.3 + arm base 2.0 + 5 x 2.35 + 1.1 + 0.25 + peg 0.159 +
  // cam1 0.08 kg.
  EXPECT_NEAR(model.totalMass(), 25.0 + 0.3 + 2.0 + 5 * 2.35 + 1.1 + 0.25 + 0.159 + 0.08, 1e-12);
  // Yaw inertia at q = 0: the platform's izz plus, by the parallel-axis theorem, at least the
  // hanging arm's mass at 0.15 m from the axis (the rest: cam0, the link COM offsets and the
  // links' own inertia about the vertical).
  const double arm_mass = model.totalMass() - 25.0 - 0.3;
  const MatrixN M = massMatrix(VectorN::Zero());
  EXPECT_GT(M(0, 0), 4.0 + arm_mass * 0.15 * 0.15);
  EXPECT_LT(M(0, 0), 4.0 + arm_mass * 0.15 * 0.15 + 0.3);
}

}  // namespace
}  // namespace samfov
