// Closed-loop identity of the velocity-controlled base (paper III-C, docs/architecture.md):
// with the admittance (21), tau_comp and the M_a/C_a weighting, a base that accelerates at the
// admittance's qdd_b,des and the TRUE arm rows M_mb qdd_b + M_mm qdd_m + C qd|_m + g_m = tau_m
// give the modified system (22), M_a qdd + C_a qd = tau - g - tau_comp, whose task-space dynamics
// decouple: Lambda_i nudot_i + mu_ii nu_i = F_ci for every task i (the controller compensates the
// off-diagonal mu blocks, (14)). The identity must hold when the admittance state qd_b,des
// differs from the measured rate (a lagging inner loop), which is what broke the off-axis
// admittance runs: with the damping of (21) on qd_b,des the base row of (22) and the
// admittance disagree by D_adm (qd_b,des - qd_b) / M_adm and the identity fails.

#include <gtest/gtest.h>

#include <random>

#include "control_test_util.hpp"
#include "samfov/control/hierarchical_controller.hpp"
#include "samfov/model/dynamics.hpp"

namespace samfov {
namespace {

using test::bentConfiguration;
using test::kDeg;

struct Residuals {
  double task[3] = {0.0, 0.0, 0.0};  // |Lambda_i nudot_i + mu_ii nu_i - F_ci| / scale_i
};

// Task-space residuals of the decoupled closed loop for a base acceleration `base_accel`.
Residuals taskResiduals(const RobotModel& model, const HierarchicalWorkspace& w, const VectorN& q,
                        const VectorN& qd, const VectorN& tau, double base_accel) {
  RobotData data;
  computeAllTerms(model, data, q, qd);
  const VectorN Cqd = data.C * qd;
  // Arm rows of the true dynamics with the base acceleration prescribed.
  const Eigen::Matrix<double, kDof - 1, 1> rhs = tau.tail<kDof - 1>() - data.g.tail<kDof - 1>() -
                                                 Cqd.tail<kDof - 1>() -
                                                 data.M.col(0).tail<kDof - 1>() * base_accel;
  VectorN qdd;
  qdd[0] = base_accel;
  qdd.tail<kDof - 1>() = data.M.bottomRightCorner<kDof - 1, kDof - 1>().llt().solve(rhs);
  const VectorN nu_dot = w.Jbar * qdd + w.Jbar_dot * qd;
  const VectorN lhs = w.Lambda * nu_dot;
  Residuals r;
  const int start[3] = {0, kTask2Row, kTask3Row};
  const int size[3] = {6, 1, 1};
  for (int i = 0; i < 3; ++i) {
    const auto rows = Eigen::seqN(start[i], size[i]);
    const Eigen::VectorXd mu_ii_nu =
        w.mu(rows, rows) * w.nu(rows);  // diagonal block of mu on its own task
    const Eigen::VectorXd residual = lhs(rows) + mu_ii_nu - w.F_c(rows);
    const double scale = w.F_c(rows).norm() + lhs(rows).norm() + mu_ii_nu.norm();
    r.task[i] = residual.norm() / scale;
  }
  return r;
}

class AdmittanceIdentityTest : public ::testing::TestWithParam<bool> {
 protected:
  const RobotModel& model() const {
    return GetParam() ? test::offsetMountModel() : test::samModel();
  }
};

TEST_P(AdmittanceIdentityTest, TaskDynamicsDecoupleWithALaggingBase) {
  const RobotModel& robot = model();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-10.0 * kDeg, 10.0 * kDeg);
  std::uniform_real_distribution<double> rate(-0.3, 0.3);
  double worst = 0.0, worst_old = 1e300;
  for (int trial = 0; trial < 8; ++trial) {
    VectorN q = bentConfiguration();
    VectorN qd;
    for (int i = 0; i < kDof; ++i) {
      q[i] += angle(rng);
      qd[i] = rate(rng);
    }
    // Task errors small enough that no torque limit is reached (status kOk): the tool tip 1 cm
    // off its reference, the yaw 5 deg off.
    RobotData data;
    TaskReferences refs = holdCurrentReferences(robot, data, q);
    refs.T_W_Ed.translation() += Eigen::Vector3d(0.01, -0.005, 0.005);
    refs.yaw_d = q[0] + 5.0 * kDeg;
    ControllerGains gains;
    HierarchicalController controller(robot, gains, BaseMode::kVelocity, 1e-3);
    RobotState state;
    state.q = q;
    state.qd = qd;
    // The admittance state lags the measured rate (as behind a finite inner loop).
    const double rate_des = qd[0] + 0.05;
    state.qd[0] = rate_des;
    controller.reset(state);
    state.qd[0] = qd[0];
    RobotCommand command;
    ASSERT_EQ(controller.step(state, refs, command), ControlStatus::kOk) << "trial " << trial;
    const HierarchicalWorkspace& w = controller.workspace();
    // The base row of (22) at the measured rate is what the admittance integrated.
    EXPECT_NEAR(w.base_accel_des,
                (w.tau_base - gains.admittance.damping * qd[0]) / gains.admittance.inertia, 1e-12);
    const Residuals r = taskResiduals(robot, w, q, qd, command.tau, w.base_accel_des);
    for (int i = 0; i < 3; ++i) {
      EXPECT_LT(r.task[i], 1e-8) << "task " << i + 1 << ", trial " << trial;
      worst = std::max(worst, r.task[i]);
    }
    // Negative control: the base acceleration of (21) with the damping on qd_b,des breaks it.
    const double old_accel =
        (w.tau_base - gains.admittance.damping * rate_des) / gains.admittance.inertia;
    const Residuals r_old = taskResiduals(robot, w, q, qd, command.tau, old_accel);
    const double old_max = std::max({r_old.task[0], r_old.task[1], r_old.task[2]});
    worst_old = std::min(worst_old, old_max);
  }
  std::printf("admittance identity: worst residual %.2e; with D_adm on qd_b,des at least %.2e\n",
              worst, worst_old);
  EXPECT_GT(worst_old, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Mounts, AdmittanceIdentityTest, ::testing::Bool());

}  // namespace
}  // namespace samfov
