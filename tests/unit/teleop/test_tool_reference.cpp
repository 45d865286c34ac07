// ToolReference: the limits hold for any command, a zero command stops within v^2 / 2a, and
// the workspace's faces are never crossed.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "samfov/teleop/tool_reference.hpp"

namespace samfov::teleop {
namespace {

constexpr double kDt = 1e-3;

Eigen::Isometry3d startPose() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << 0.4, 0.0, 0.6;
  return T;
}

TEST(ToolReference, RandomCommandsRespectSpeedAccelerationAndWorkspace) {
  TeleopLimits L;
  ToolReference ref(L);
  ref.reset(startPose());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  Eigen::Vector3d v_prev = Eigen::Vector3d::Zero(), w_prev = Eigen::Vector3d::Zero();
  Eigen::Vector3d cmd_v = Eigen::Vector3d::Zero(), cmd_w = Eigen::Vector3d::Zero();
  for (int k = 0; k < 60000; ++k) {
    if (k % 200 == 0) {  // a new random (often saturating) command every 0.2 s
      cmd_v = {u(rng), u(rng), u(rng)};
      cmd_w = {u(rng), u(rng), u(rng)};
    }
    ref.step(kDt, cmd_v, cmd_w);
    const Eigen::Vector3d v = ref.linearVelocity(), w = ref.angularVelocity();
    ASSERT_LE(v.norm(), L.linear_speed_m_s + 1e-12);
    ASSERT_LE(w.norm(), L.angular_speed_rad_s + 1e-12);
    // Per-period change within the acceleration limit, also at the workspace's faces (the
    // speed towards a face is already down to sqrt(2 a d) there).
    ASSERT_LE((v - v_prev).norm(), L.linear_accel_m_s2 * kDt + 1e-9);
    ASSERT_LE((w - w_prev).norm(), L.angular_accel_rad_s2 * kDt + 1e-12);
    const Eigen::Vector3d p = ref.pose().translation();
    ASSERT_TRUE((p.array() >= L.workspace_min.array() - 1e-12).all()) << p.transpose();
    ASSERT_TRUE((p.array() <= L.workspace_max.array() + 1e-12).all()) << p.transpose();
    ASSERT_NEAR(ref.pose().linear().determinant(), 1.0, 1e-9);
    v_prev = v;
    w_prev = w;
  }
}

TEST(ToolReference, ReleaseFromFullSpeedStopsWithinTheBrakingDistance) {
  TeleopLimits L;
  for (const Eigen::Vector3d& dir :
       {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, -1, 1).normalized(),
        Eigen::Vector3d(0.3, 0.4, -0.5).normalized()}) {
    ToolReference ref(L);
    ref.reset(startPose());
    for (int k = 0; k < 2000; ++k) ref.step(kDt, dir * 1.0, Eigen::Vector3d::Zero());
    ASSERT_NEAR(ref.linearVelocity().norm(), L.linear_speed_m_s, 1e-12);
    const Eigen::Vector3d p0 = ref.pose().translation();
    int k = 0;
    for (; k < 5000 && !ref.atRest(); ++k)
      ref.step(kDt, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    const double travel = (ref.pose().translation() - p0).norm();
    const double bound = L.linear_speed_m_s * L.linear_speed_m_s / (2.0 * L.linear_accel_m_s2);
    EXPECT_LE(travel, bound + L.linear_speed_m_s * kDt);
    EXPECT_GE(travel, 0.95 * bound);  // it decelerates at the limit, not harder
    EXPECT_NEAR(k * kDt, L.linear_speed_m_s / L.linear_accel_m_s2, 2 * kDt);
    // And it then holds.
    const Eigen::Vector3d p_rest = ref.pose().translation();
    for (int i = 0; i < 1000; ++i) ref.step(kDt, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    EXPECT_EQ((ref.pose().translation() - p_rest).norm(), 0.0);
  }
}

TEST(ToolReference, StopsAtAWorkspaceFaceWithoutOvershoot) {
  TeleopLimits L;
  L.workspace_max.z() = 0.62;  // 2 cm above the start
  ToolReference ref(L);
  ref.reset(startPose());
  double max_z = 0.0;
  for (int k = 0; k < 4000; ++k) {
    ref.step(kDt, Eigen::Vector3d(0, 0, 1.0), Eigen::Vector3d::Zero());
    max_z = std::max(max_z, ref.pose().translation().z());
  }
  EXPECT_LE(max_z, 0.62 + 1e-12);
  EXPECT_NEAR(ref.pose().translation().z(), 0.62, 1e-4);
  EXPECT_LT(ref.linearVelocity().norm(), 0.01);
}

TEST(ToolReference, LeadOverTheTipIsBounded) {
  ToolReference ref{TeleopLimits{}};
  ref.reset(startPose());
  const Eigen::Vector3d tip = startPose().translation();  // the tip stalls on a surface
  for (int k = 0; k < 3000; ++k) {
    ref.step(kDt, Eigen::Vector3d(0, 0, -1.0), Eigen::Vector3d::Zero());
    ref.limitLead(tip, 0.015);
    ASSERT_LE((ref.pose().translation() - tip).norm(), 0.015 + 1e-12);
  }
  EXPECT_LE(ref.linearVelocity().dot(Eigen::Vector3d(0, 0, -1)), 1e-12);
  // Back towards the tip is free.
  ref.step(kDt, Eigen::Vector3d(0, 0, 1.0), Eigen::Vector3d::Zero());
  ref.limitLead(tip, 0.015);
  EXPECT_GT(ref.linearVelocity().z(), 0.0);
}

TEST(ToolReference, NonFiniteCommandIsNoCommand) {
  ToolReference ref{TeleopLimits{}};
  ref.reset(startPose());
  const double nan = std::nan("");
  for (int k = 0; k < 100; ++k)
    ref.step(kDt, Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d(0, nan, 0));
  EXPECT_TRUE(ref.atRest());
  EXPECT_TRUE(ref.pose().matrix().allFinite());
  EXPECT_EQ((ref.pose().translation() - startPose().translation()).norm(), 0.0);
}

TEST(ToolReference, BodyTwistAndAccelerationMatchFiniteDifferences) {
  ToolReference ref{TeleopLimits{}};
  ref.reset(startPose());
  TaskReferences a, b;
  for (int k = 0; k < 300; ++k)
    ref.step(kDt, Eigen::Vector3d(0.04, -0.02, 0.01), Eigen::Vector3d(0.1, 0.2, -0.15));
  ref.writeTo(a);
  ref.step(kDt, Eigen::Vector3d(0.04, -0.02, 0.01), Eigen::Vector3d(0.1, 0.2, -0.15));
  ref.writeTo(b);
  // Body linear velocity: R^T dp/dt.
  const Eigen::Vector3d dp = (b.T_W_Ed.translation() - a.T_W_Ed.translation()) / kDt;
  EXPECT_LT((b.T_W_Ed.linear().transpose() * dp - b.V_d.head<3>()).norm(), 1e-9);
  // Body acceleration against the difference of the body twists.
  const Eigen::Matrix<double, 6, 1> dV = (b.V_d - a.V_d) / kDt;
  EXPECT_LT((dV - b.Vdot_d).norm(), 2e-3 * std::max(1.0, b.Vdot_d.norm()));
}

}  // namespace
}  // namespace samfov::teleop
