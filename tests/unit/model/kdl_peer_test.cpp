// Peer check of samfov::model against KDL (orocos-kdl) at 1000 random states: M (CRBA vs
// ChainDynParam::JntToMass), C qd (vs JntToCoriolis), g (vs JntToGravity), the tool-tip pose
// (vs ChainFkSolverPos_recursive), its body Jacobian (vs ChainJntToJacSolver rotated into the tip
// frame) and the body Jacobian's derivative (vs ChainJntToJacDotSolver, BODYFIXED).
#include <gtest/gtest.h>

#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include <cstdio>
#include <random>

#include "samfov/model/dynamics.hpp"
#include "samfov/model/kinematics.hpp"
#include "unit/model/kdl_chain_from_urdf.hpp"
#include "unit/model/model_test_util.hpp"

namespace samfov {
namespace {

constexpr int kStates = 1000;
constexpr double kTolerance = 1e-9;

KDL::JntArray toKdl(const VectorN& v) {
  KDL::JntArray out(kDof);
  for (int i = 0; i < kDof; ++i) out(i) = v[i];
  return out;
}

class KdlPeerTest : public ::testing::Test {
 protected:
  const RobotModel& model = test::samModel();
  const test::KdlPeer peer = test::kdlChainFromUrdfFile(test::samUrdfPath(), "tool_tip");
};

TEST_F(KdlPeerTest, ChainMatchesTheModelStructure) {
  EXPECT_EQ(static_cast<int>(peer.chain.getNrOfJoints()), kDof);
  EXPECT_EQ(peer.root_link, model.root_link);
  EXPECT_EQ(peer.root_link, "world");
  EXPECT_EQ(peer.chain.getSegment(0).getJoint().getName(), "base_yaw");
  EXPECT_EQ(model.bodies[0].joint_name, "base_yaw");
  EXPECT_EQ(model.frames[model.ee_frame].name, "tool_tip");
  // The KDL chain's total mass (its own algebra, cameras lumped) equals the model's.
  double kdl_mass = 0.0;
  for (unsigned i = 0; i < peer.chain.getNrOfSegments(); ++i) {
    kdl_mass += peer.chain.getSegment(i).getInertia().getMass();
  }
  EXPECT_NEAR(kdl_mass, model.totalMass(), 1e-12);
}

TEST_F(KdlPeerTest, DynamicsAndJacobiansAgreeAtRandomStates) {
  const KDL::Vector gravity(model.gravity_W.x(), model.gravity_W.y(), model.gravity_W.z());
  KDL::ChainDynParam dyn(peer.chain, gravity);
  KDL::ChainJntToJacSolver jac_solver(peer.chain);
  KDL::ChainFkSolverPos_recursive fk_solver(peer.chain);
  KDL::ChainJntToJacDotSolver jacdot_solver(peer.chain);
  jacdot_solver.setRepresentation(KDL::ChainJntToJacDotSolver::BODYFIXED);

  KDL::JntSpaceInertiaMatrix M_kdl(kDof);
  KDL::JntArray coriolis_kdl(kDof), gravity_kdl(kDof);
  KDL::Jacobian J_kdl(kDof);
  KDL::Jacobian Jdot_kdl(kDof);
  KDL::Frame T_kdl;

  RobotData data;
  std::mt19937 rng(20260612);
  double err_M = 0, err_Cqd = 0, err_g = 0, err_J = 0, err_T = 0, err_Jdot = 0;
  for (int s = 0; s < kStates; ++s) {
    const VectorN q = test::randomConfiguration(model, rng);
    const VectorN qd = test::randomVelocity(model, rng);
    const KDL::JntArray q_kdl = toKdl(q);
    const KDL::JntArray qd_kdl = toKdl(qd);
    ASSERT_GE(dyn.JntToMass(q_kdl, M_kdl), 0);
    ASSERT_GE(dyn.JntToCoriolis(q_kdl, qd_kdl, coriolis_kdl), 0);
    ASSERT_GE(dyn.JntToGravity(q_kdl, gravity_kdl), 0);
    ASSERT_GE(jac_solver.JntToJac(q_kdl, J_kdl), 0);
    ASSERT_GE(fk_solver.JntToCart(q_kdl, T_kdl), 0);
    ASSERT_GE(jacdot_solver.JntToJacDot(KDL::JntArrayVel(q_kdl, qd_kdl), Jdot_kdl), 0);

    computeAllTerms(model, data, q, qd);
    const VectorN Cqd = data.C * qd;
    const Eigen::Isometry3d T_W_E = framePose(model, data, model.ee_frame);
    Matrix6N J_E, Jdot_E;
    frameBodyJacobian(model, data, model.ee_frame, J_E);
    frameBodyJacobianDot(model, data, model.ee_frame, Jdot_E);

    const Eigen::Matrix3d R = T_W_E.linear();
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) {
        const double kdl_value = r < 3 ? (c < 3 ? T_kdl.M(r, c) : T_kdl.p(r)) : (c < 3 ? 0 : 1);
        err_T = std::max(err_T, std::abs(T_W_E.matrix()(r, c) - kdl_value));
      }
    }
    for (int i = 0; i < kDof; ++i) {
      for (int j = 0; j < kDof; ++j) err_M = std::max(err_M, std::abs(data.M(i, j) - M_kdl(i, j)));
      err_Cqd = std::max(err_Cqd, std::abs(Cqd[i] - coriolis_kdl(i)));
      err_g = std::max(err_g, std::abs(data.g[i] - gravity_kdl(i)));
      // KDL: tip point, base axes, [v; w]. Body Jacobian: [R^T v; R^T w].
      const Eigen::Vector3d v_W(J_kdl(0, i), J_kdl(1, i), J_kdl(2, i));
      const Eigen::Vector3d w_W(J_kdl(3, i), J_kdl(4, i), J_kdl(5, i));
      Vector6 body_col;
      body_col << R.transpose() * v_W, R.transpose() * w_W;
      err_J = std::max(err_J, (J_E.col(i) - body_col).cwiseAbs().maxCoeff());
    }
    // KDL's BODYFIXED Jdot: tip point, tip axes, [v; w], as the body Jacobian's derivative.
    for (int i = 0; i < kDof; ++i) {
      for (int k = 0; k < 6; ++k) {
        err_Jdot = std::max(err_Jdot, std::abs(Jdot_E(k, i) - Jdot_kdl(k, i)));
      }
    }
  }
  std::printf(
      "max |error| vs KDL over %d states: M %.3e, C*qd %.3e, g %.3e, T_W_E %.3e, "
      "J_E %.3e, Jdot_E %.3e\n",
      kStates, err_M, err_Cqd, err_g, err_T, err_J, err_Jdot);
  EXPECT_LT(err_M, kTolerance);
  EXPECT_LT(err_Cqd, kTolerance);
  EXPECT_LT(err_g, kTolerance);
  EXPECT_LT(err_T, kTolerance);
  EXPECT_LT(err_J, kTolerance);
  EXPECT_LT(err_Jdot, kTolerance);
}

}  // namespace
}  // namespace samfov
