// Gains YAML (documented defaults, strict errors) and the yaw set-point shaping and clamping.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "control_test_util.hpp"
#include "samfov/control/controller_gains_io.hpp"
#include "samfov/control/setpoint_shaper.hpp"
#include "samfov/core/error.hpp"
#include "samfov/core/yaml_util.hpp"

namespace samfov {
namespace {

using test::bentConfiguration;
using test::kDeg;
using test::samModel;

ControllerGains fromText(const std::string& text) {
  return readControllerGains(yaml::loadString(text, "gains.yaml"));
}

void expectErrorMentioning(const std::string& text, const std::string& needle) {
  try {
    fromText(text);
    FAIL() << "no error for: " << text;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("gains.yaml"), std::string::npos) << e.what();
  }
}

TEST(GainsIo, DefaultFileMatchesTheDocumentedDefaults) {
  const ControllerGains file = loadControllerGains(defaultControllerGainsPath());
  const ControllerGains code;
  EXPECT_EQ(controllerGainsToYaml(file), controllerGainsToYaml(code));
  EXPECT_DOUBLE_EQ(file.ee.K_P.x(), 1000.0);
  EXPECT_DOUBLE_EQ(file.ee.K_O.x(), 60.0);
  EXPECT_DOUBLE_EQ(file.elbow.K_D, 3.0);
  EXPECT_DOUBLE_EQ(file.admittance.inertia, 7.2);
  EXPECT_DOUBLE_EQ(file.admittance.damping, 64.0);
}

TEST(GainsIo, PartialFilesOverrideAndRoundTrip) {
  const ControllerGains g = fromText(
      "ee: {K_P: 500, K_D: [1, 2, 3, 4, 5, 6]}\n"
      "yaw: {K_O: 12.5, feedforward: false}\n"
      "shaper: {max_rate_deg_s: 10}\n");
  EXPECT_EQ(g.ee.K_P, Eigen::Vector3d::Constant(500.0));
  EXPECT_DOUBLE_EQ(g.ee.K_D[5], 6.0);
  EXPECT_DOUBLE_EQ(g.yaw.K_O, 12.5);
  EXPECT_FALSE(g.yaw.feedforward);
  EXPECT_NEAR(g.shaper.max_rate, 10.0 * kDeg, 1e-12);
  EXPECT_DOUBLE_EQ(g.yaw.K_D, ControllerGains{}.yaw.K_D);
  const ControllerGains again = fromText(controllerGainsToYaml(g));
  EXPECT_EQ(controllerGainsToYaml(again), controllerGainsToYaml(g));
}

TEST(GainsIo, ErrorsNameTheFieldAndWhatWasExpected) {
  expectErrorMentioning("ee: {K_Q: 3}\n", "K_Q");
  expectErrorMentioning("bogus: 1\n", "bogus");
  expectErrorMentioning("yaw: {K_O: -1}\n", "yaw.K_O");
  expectErrorMentioning("ee: {K_D: [1, 2, 3]}\n", "ee.K_D");
  expectErrorMentioning("ee: {K_P: stiff}\n", "ee.K_P");
  expectErrorMentioning("admittance: {M: 0}\n", "admittance.M");
  expectErrorMentioning("safety: {effort_scale: 1.5}\n", "safety.effort_scale");
  expectErrorMentioning("yaw: {feedforward: maybe}\n", "yaw.feedforward");
  expectErrorMentioning("[1, 2]\n", "expected a map");
  EXPECT_THROW(loadControllerGains("/nonexistent/gains.yaml"), Error);
}

TEST(Shaper, FiftyDegreeStepRespectsRateAndAccelerationLimits) {
  ShaperGains gains;
  MinimumJerkShaper shaper(gains);
  shaper.reset(0.0);
  shaper.setTarget(50.0 * kDeg);
  const double dt = 1e-3;
  ShapedReference previous = shaper.current();
  double peak_rate = 0.0, peak_accel = 0.0, peak_jerk = 0.0;
  for (int k = 0; k < 10000 && !shaper.atRest(); ++k) {
    const ShapedReference r = shaper.advance(dt);
    peak_rate = std::max(peak_rate, std::abs(r.rate));
    peak_accel = std::max(peak_accel, std::abs(r.accel));
    peak_jerk = std::max(peak_jerk, std::abs(r.accel - previous.accel) / dt);
    // Consistency: the rate is the derivative of the position (trapezoid over one step).
    EXPECT_NEAR(r.position - previous.position, 0.5 * dt * (r.rate + previous.rate), 1e-7);
    previous = r;
  }
  EXPECT_TRUE(shaper.atRest());
  EXPECT_DOUBLE_EQ(shaper.current().position, 50.0 * kDeg);
  EXPECT_LE(peak_rate, gains.max_rate * 1.001);
  EXPECT_LE(peak_accel, gains.max_accel * 1.001);
  EXPECT_LT(peak_jerk, 10.0);  // bounded: no impulse, no acceleration jump
  EXPECT_LT(shaper.duration(), 4.0);
  std::printf("50 deg shaped step: duration %.3f s, peak rate %.3f rad/s, peak accel %.3f\n",
              shaper.duration(), peak_rate, peak_accel);
}

TEST(Shaper, RetargetingMidFlightIsContinuous) {
  MinimumJerkShaper shaper;
  shaper.reset(0.0);
  shaper.setTarget(0.8);
  ShapedReference before;
  for (int k = 0; k < 700; ++k) before = shaper.advance(1e-3);
  shaper.setTarget(-0.3);
  const ShapedReference after = shaper.advance(1e-3);
  EXPECT_NEAR(after.position, before.position, 1e-3);
  EXPECT_NEAR(after.rate, before.rate, 2e-3);
  EXPECT_NEAR(after.accel, before.accel, 0.05);
  for (int k = 0; k < 20000 && !shaper.atRest(); ++k) shaper.advance(1e-3);
  EXPECT_DOUBLE_EQ(shaper.current().position, -0.3);
}

// SAM with the arm hung ON the yaw axis (0.15 m below the platform), whatever mount the default
// URDF has: there the yaw and A1 axes are collinear and "A1 turns back by the yaw" is exact.
const RobotModel& coaxialMountModel() {
  static const RobotModel model = test::samModelWithMount("0 0 -0.15", "sam_coaxial_mount.urdf");
  return model;
}

TEST(YawClamp, A1TurnsBackByTheYawAndTargetsKeepTheMargin) {
  const RobotModel& model = coaxialMountModel();
  ASSERT_LT(model.bodies[1].T_parent_joint.translation().head<2>().norm(), 1e-12)
      << "the yaw and A1 axes must be collinear";
  RobotData data;
  // Independent check of the follow relation: turning the base by d and A1 by the generator's
  // sign keeps the tool tip still (the yaw and A1 axes are collinear). On an off-axis mount the
  // relation is only approximate (the default URDF: A1 turned 34.6 deg for a 49.8 deg yaw in the
  // offset-mount Fig. 4 run), and the clamp is then conservative there.
  const VectorN q = bentConfiguration();
  forwardKinematics(model, data, q);
  const Eigen::Isometry3d T0 = framePose(model, data, model.ee_frame);
  const YawRange range = followableYawRange(model, q, 0.0);
  const double a1_upper = model.bodies[1].limits.upper, a1_lower = model.bodies[1].limits.lower;
  // Find the sign from the range: moving to range.upper drives A1 to one of its limits.
  VectorN q_follow = q;
  q_follow[0] = range.upper;
  const double d = range.upper - q[0];
  double best = 1e9;
  for (double sign : {-1.0, 1.0}) {
    q_follow[1] = q[1] + sign * d;
    forwardKinematics(model, data, q_follow);
    const double err =
        (framePose(model, data, model.ee_frame).translation() - T0.translation()).norm();
    if (err < best) best = err;
    if (err < 1e-9) {
      EXPECT_TRUE(std::abs(q_follow[1] - a1_upper) < 1e-9 ||
                  std::abs(q_follow[1] - a1_lower) < 1e-9)
          << "the range ends where A1 reaches a limit";
    }
  }
  EXPECT_LT(best, 1e-9);

  const double margin = 10.0 * kDeg;
  const YawRange with_margin = followableYawRange(model, q, margin);
  EXPECT_NEAR(range.upper - with_margin.upper, margin, 1e-9);
  EXPECT_NEAR(with_margin.lower - range.lower, margin, 1e-9);
  YawReferenceGenerator generator(model);
  generator.reset(q);
  EXPECT_NEAR(generator.setTarget(50.0 * kDeg, q), 50.0 * kDeg, 1e-12);  // well inside
  EXPECT_NEAR(generator.setTarget(10.0, q), with_margin.upper, 1e-12);   // clamped
  EXPECT_NEAR(generator.setTarget(-10.0, q), with_margin.lower, 1e-12);
}

}  // namespace
}  // namespace samfov
