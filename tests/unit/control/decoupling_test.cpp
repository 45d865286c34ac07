// Identities of the decoupling (docs/architecture.md, Hierarchical controller): null-space
// projections, block-diagonal Lambda, the analytic Jbardot against a central difference,
// Lambdadot = mu + mu^T.

#include <gtest/gtest.h>

#include <random>
#include <tuple>

#include <Eigen/LU>

#include "control_test_util.hpp"
#include "samfov/control/hierarchical_controller.hpp"

namespace samfov {
namespace {

using test::bentConfiguration;
using test::kDeg;
using test::samModel;

struct Sample {
  VectorN q;
  VectorN qd;
};

// Random bent states around the default configuration (away from the straight-arm singularity).
std::vector<Sample> samples(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(-25.0 * kDeg, 25.0 * kDeg);
  std::uniform_real_distribution<double> rate(-0.8, 0.8);
  std::vector<Sample> out;
  for (int k = 0; k < count; ++k) {
    Sample s;
    s.q = bentConfiguration();
    s.qd.setZero();
    for (int i = 0; i < kDof; ++i) {
      s.q[i] += angle(rng);
      s.qd[i] = rate(rng);
    }
    out.push_back(s);
  }
  return out;
}

MatrixN lambdaFromDefinition(const HierarchicalWorkspace& w) {
  const MatrixN Jbar_inv = w.Jbar.partialPivLu().inverse();
  return Jbar_inv.transpose() * w.M_w * Jbar_inv;
}

// Both base modes, on SAM's URDF and on the off-axis-mount variant.
class DecouplingTest : public ::testing::TestWithParam<std::tuple<BaseMode, bool>> {
 protected:
  BaseMode mode() const { return std::get<0>(GetParam()); }
  const RobotModel& model() const {
    return std::get<1>(GetParam()) ? test::offsetMountModel() : samModel();
  }
};

TEST_P(DecouplingTest, NullSpaceProjectionsAreExact) {
  HierarchicalController controller(model(), ControllerGains{}, mode());
  for (const Sample& s : samples(50, 1)) {
    ASSERT_EQ(controller.computeDecoupling(s.q, s.qd), ControlStatus::kOk);
    const HierarchicalWorkspace& w = controller.workspace();
    const Eigen::Matrix<double, 6, kDof> J1_aug = w.J_aug.topRows<6>();
    const Eigen::Matrix<double, 7, kDof> J2_aug = w.J_aug.topRows<7>();
    const double scale1 = J1_aug.norm(), scale2 = J2_aug.norm();
    // J_{i-1}^aug N_i^T = 0 and J_{i-1}^aug M^-1 N_i = 0 (docs/architecture.md, Safety; J N = 0
    // is not an identity).
    EXPECT_LT((J1_aug * w.N2_T).norm() / scale1, 1e-12);
    EXPECT_LT((J2_aug * w.N3_T).norm() / scale2, 1e-12);
    EXPECT_LT((J1_aug * w.M_w_inv * w.N2_T.transpose()).norm() / (scale1 * w.M_w_inv.norm()),
              1e-12);
    EXPECT_LT((J2_aug * w.M_w_inv * w.N3_T.transpose()).norm() / (scale2 * w.M_w_inv.norm()),
              1e-12);
    // A secondary-task torque does not accelerate the tool tip: J1 M^-1 tau_2 = 0, and a
    // third-task torque moves neither the tool tip nor the base: J2aug M^-1 tau_3 = 0.
    const VectorN tau2 = w.Jbar.row(kTask2Row).transpose() * 25.0;
    const VectorN tau3 = w.Jbar.row(kTask3Row).transpose() * 7.0;
    EXPECT_LT((J1_aug * w.M_w_inv * tau2).norm() / (scale1 * (w.M_w_inv * tau2).norm()), 1e-12);
    EXPECT_LT((J2_aug * w.M_w_inv * tau3).norm() / (scale2 * (w.M_w_inv * tau3).norm()), 1e-12);
  }
}

TEST_P(DecouplingTest, LambdaIsBlockDiagonalAndJbarInverseIdentityHolds) {
  HierarchicalController controller(model(), ControllerGains{}, mode());
  double worst_ratio = 0.0, worst_inverse = 0.0;
  for (const Sample& s : samples(50, 2)) {
    ASSERT_EQ(controller.computeDecoupling(s.q, s.qd), ControlStatus::kOk);
    const HierarchicalWorkspace& w = controller.workspace();
    const MatrixN Lambda = lambdaFromDefinition(w);  // (11) through an LU of Jbar
    MatrixN off = Lambda;
    off.topLeftCorner<6, 6>().setZero();
    off(kTask2Row, kTask2Row) = 0.0;
    off(kTask3Row, kTask3Row) = 0.0;
    worst_ratio = std::max(worst_ratio, off.cwiseAbs().maxCoeff() / Lambda.cwiseAbs().maxCoeff());
    EXPECT_LT(controller.lambdaOffDiagonalRatio(), 1e-9);
    // The blocks equal (Jbar_i M^-1 Jbar_i^T)^-1 as used by the controller.
    EXPECT_LT(test::relativeError(Lambda, w.Lambda), 1e-9);
    // Jbar^-1 = M^-1 Jbar^T blkdiag(Lambda_i).
    worst_inverse =
        std::max(worst_inverse, (w.Jbar * w.Jbar_inv - MatrixN::Identity()).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst_ratio, 1e-9);
  EXPECT_LT(worst_inverse, 1e-9);
  RecordProperty("lambda_offdiag_ratio_max", std::to_string(worst_ratio));
  std::printf("Lambda off-diagonal/max ratio (worst of 50): %.3e; |Jbar Jbar^-1 - I| max %.3e\n",
              worst_ratio, worst_inverse);
}

TEST_P(DecouplingTest, AnalyticJbarDotMatchesCentralDifference) {
  HierarchicalController controller(model(), ControllerGains{}, mode());
  const double h = 1e-6;
  double worst = 0.0;
  for (const Sample& s : samples(30, 3)) {
    ASSERT_EQ(controller.computeDecoupling(s.q + h * s.qd, s.qd), ControlStatus::kOk);
    const MatrixN Jbar_plus = controller.workspace().Jbar;
    ASSERT_EQ(controller.computeDecoupling(s.q - h * s.qd, s.qd), ControlStatus::kOk);
    const MatrixN Jbar_minus = controller.workspace().Jbar;
    ASSERT_EQ(controller.computeDecoupling(s.q, s.qd), ControlStatus::kOk);
    const MatrixN numeric = (Jbar_plus - Jbar_minus) / (2.0 * h);
    const double error = test::relativeError(controller.workspace().Jbar_dot, numeric);
    worst = std::max(worst, error);
    EXPECT_LT(error, 1e-6);
  }
  std::printf("Jbardot analytic vs central difference, worst relative error: %.3e\n", worst);
}

TEST(DecouplingTorqueMode, LambdaDotEqualsMuPlusMuTranspose) {
  for (const RobotModel* model : {&samModel(), &test::offsetMountModel()}) {
    HierarchicalController controller(*model, ControllerGains{}, BaseMode::kTorque);
    const double h = 1e-6;
    double worst = 0.0;
    for (const Sample& s : samples(30, 4)) {
      ASSERT_EQ(controller.computeDecoupling(s.q + h * s.qd, s.qd), ControlStatus::kOk);
      const MatrixN Lambda_plus = controller.workspace().Lambda;
      ASSERT_EQ(controller.computeDecoupling(s.q - h * s.qd, s.qd), ControlStatus::kOk);
      const MatrixN Lambda_minus = controller.workspace().Lambda;
      ASSERT_EQ(controller.computeDecoupling(s.q, s.qd), ControlStatus::kOk);
      const MatrixN& mu = controller.workspace().mu;
      const MatrixN numeric = (Lambda_plus - Lambda_minus) / (2.0 * h);
      const double error = test::relativeError(mu + mu.transpose(), numeric);
      worst = std::max(worst, error);
      EXPECT_LT(error, 1e-6);
    }
    std::printf("Lambdadot vs mu + mu^T, worst relative error: %.3e\n", worst);
  }
}

TEST(DecouplingTorqueMode, MuMatchesDefinitionWithLuInverse) {
  HierarchicalController controller(samModel(), ControllerGains{}, BaseMode::kTorque);
  for (const Sample& s : samples(10, 5)) {
    ASSERT_EQ(controller.computeDecoupling(s.q, s.qd), ControlStatus::kOk);
    const HierarchicalWorkspace& w = controller.workspace();
    const MatrixN Jinv = w.Jbar.partialPivLu().inverse();
    const MatrixN mu = Jinv.transpose() * (w.data.C - w.data.M * Jinv * w.Jbar_dot) * Jinv;
    EXPECT_LT(test::relativeError(w.mu, mu), 1e-8);
  }
}

// Near the straight arm the task inverses are damped, never the projectors: the projection
// identities stay exact while the status reports the damping.
TEST(DecouplingNearSingular, DampingLeavesTheProjectorsExact) {
  HierarchicalController controller(samModel(), ControllerGains{}, BaseMode::kTorque);
  const VectorN q = bentConfiguration() * 0.03;
  ASSERT_EQ(controller.computeDecoupling(q, VectorN::Constant(0.1)),
            ControlStatus::kDampedNearSingular);
  const HierarchicalWorkspace& w = controller.workspace();
  EXPECT_GT(w.damping[0], 0.0);
  const Eigen::Matrix<double, 6, kDof> J1 = w.J_aug.topRows<6>();
  const Eigen::Matrix<double, 7, kDof> J2_aug = w.J_aug.topRows<7>();
  EXPECT_LT((J1 * w.N2_T).norm() / J1.norm(), 1e-9);
  EXPECT_LT((J2_aug * w.N3_T).norm() / J2_aug.norm(), 1e-9);
  EXPECT_LT((J1 * w.M_w_inv * w.N2_T.transpose()).norm() / (J1.norm() * w.M_w_inv.norm()), 1e-9);
}

TEST(DecouplingAdmittanceMode, UsesAdmittanceWeighting) {
  ControllerGains gains;
  HierarchicalController controller(samModel(), gains, BaseMode::kVelocity);
  const Sample s = samples(1, 6)[0];
  ASSERT_EQ(controller.computeDecoupling(s.q, s.qd), ControlStatus::kOk);
  const HierarchicalWorkspace& w = controller.workspace();
  EXPECT_DOUBLE_EQ(w.M_w(0, 0), gains.admittance.inertia);
  EXPECT_DOUBLE_EQ(w.C_w(0, 0), gains.admittance.damping);
  EXPECT_EQ(w.M_w.row(0).tail<kDof - 1>().norm(), 0.0);
  EXPECT_EQ(w.C_w.col(0).tail<kDof - 1>().norm(), 0.0);
  EXPECT_LT(
      test::relativeError(w.M_w.bottomRightCorner<7, 7>(), w.data.M.bottomRightCorner<7, 7>()),
      1e-15);
}

INSTANTIATE_TEST_SUITE_P(ModesAndMounts, DecouplingTest,
                         ::testing::Combine(::testing::Values(BaseMode::kTorque,
                                                              BaseMode::kVelocity),
                                            ::testing::Bool()));

}  // namespace
}  // namespace samfov
