// The virtual fixture: inside its capture zone it pulls the tip onto the hole's axis and turns
// the peg onto -z_H; outside it does nothing; integrated, it converges.
#include <gtest/gtest.h>

#include <cmath>

#include "samfov/teleop/virtual_fixture.hpp"

namespace samfov::teleop {
namespace {

Eigen::Isometry3d hole() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << 0.35, 0.0, 0.30;
  T.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  return T;
}

/// A tool above the hole with the peg (z_E) roughly down.
Eigen::Isometry3d tool(const Eigen::Vector3d& offset_H, double tilt_rad) {
  const Eigen::Isometry3d H = hole();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(tilt_rad, Eigen::Vector3d::UnitY()).toRotationMatrix() *
               (H.linear() * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix());
  T.translation() = H * offset_H;
  return T;
}

FixtureTwist fix(const FixtureConfig& c, const Eigen::Isometry3d& T) {
  return virtualFixture(c, T.translation(), T.linear(), hole());
}

TEST(VirtualFixture, InactiveOutsideTheCaptureZone) {
  FixtureConfig c;
  EXPECT_FALSE(fix(c, tool({0.031, 0, 0.05}, 0.0)).active);
  EXPECT_FALSE(fix(c, tool({0.0, 0, 0.081}, 0.0)).active);
  c.enabled = false;
  EXPECT_FALSE(fix(c, tool({0.01, 0, 0.05}, 0.0)).active);
}

TEST(VirtualFixture, PullsOntoTheAxisAndAlignsThePeg) {
  FixtureConfig c;
  Eigen::Isometry3d T = tool({0.02, -0.01, 0.05}, 0.15);
  const double dt = 1e-3;
  FixtureTwist f = fix(c, T);
  ASSERT_TRUE(f.active);
  EXPECT_NEAR(f.lateral_offset_m, std::hypot(0.02, 0.01), 1e-12);
  EXPECT_NEAR(f.height_m, 0.05, 1e-12);
  EXPECT_LE(f.v_W.norm(), c.max_speed_m_s + 1e-15);
  // The pull has no component along the axis (the operator keeps the depth).
  EXPECT_NEAR(f.v_W.dot(hole().linear().col(2)), 0.0, 1e-15);
  for (int k = 0; k < 4000; ++k) {
    f = fix(c, T);
    T.translation() += f.v_W * dt;
    if (f.w_W.norm() > 0.0) {
      T.linear() =
          Eigen::AngleAxisd(f.w_W.norm() * dt, f.w_W.normalized()).toRotationMatrix() * T.linear();
    }
  }
  f = fix(c, T);
  EXPECT_LT(f.lateral_offset_m, 1e-5);
  EXPECT_NEAR(f.height_m, 0.05, 1e-12);
  EXPECT_GT(T.linear().col(2).dot(-hole().linear().col(2)), std::cos(1e-4));
}

TEST(VirtualFixture, NonFinitePosesDoNothing) {
  Eigen::Isometry3d T = tool({0.01, 0, 0.02}, 0.0);
  T.translation().x() = std::nan("");
  EXPECT_FALSE(fix(FixtureConfig{}, T).active);
}

}  // namespace
}  // namespace samfov::teleop
