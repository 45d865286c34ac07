#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "samfov/core/error.hpp"
#include "samfov/mission/scenario.hpp"

namespace samfov::mission {
namespace {

Scenario parse(const std::string& text) {
  return parseScenario(yaml::loadString(text, "test.yaml"));
}

std::string errorOf(const std::string& text) {
  try {
    parse(text);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, DefaultsOfAMinimalFile) {
  const Scenario s = parse("mode: torque\n");
  EXPECT_EQ(s.mode, BaseMode::kTorque);
  EXPECT_EQ(s.controller, ControllerKind::kHierarchical);
  EXPECT_DOUBLE_EQ(s.duration_s, 8.0);
  EXPECT_DOUBLE_EQ(s.yaw_step_at_s, 1.0);
  EXPECT_FALSE(s.base_yaw_target_rad.has_value());
  EXPECT_DOUBLE_EQ(s.yawStepRad(), 0.0);
  EXPECT_FALSE(s.ee_target.has_value());
  EXPECT_DOUBLE_EQ(s.admittance.inertia, 7.2);
  EXPECT_DOUBLE_EQ(s.admittance.damping, 64.0);
  EXPECT_FALSE(s.gains.has_value());
  EXPECT_TRUE(s.nominalModel());
  EXPECT_EQ(s.log_decimation, 10);
  EXPECT_NEAR(s.initial_q[2], -16.2 * M_PI / 180.0, 1e-15);
  EXPECT_NEAR(s.initial_q[4], 68.3 * M_PI / 180.0, 1e-15);
  EXPECT_NEAR(s.initial_q[6], 84.5 * M_PI / 180.0, 1e-15);
  // The default is bent: the straight-hanging arm is singular.
  EXPECT_GT(s.initial_q.cwiseAbs().sum(), 1.0);
}

TEST(Scenario, EveryKeyIsRead) {
  const Scenario s = parse(R"(
description: all keys
mode: admittance
controller: naive
duration_s: 12.5
initial_q_deg: [5, 10, -30, 15, 45, 0, 50, -10]
base_yaw_target_deg: 55
yaw_step_at_s: 2.0
ee_target: {xyz: [0.1, 0.2, 0.7], rpy_deg: [180, 0, 90], start_s: 0.5, duration_s: 3}
admittance: {M: 3.0, D: 20.0}
gains: {K_P: 900}
model_error: {mass_scale: 1.1, inertia_scale: 0.9, com_offset_m: [0, 0.01, 0],
              com_offset_random_m: 0.002, friction: 0.5, viscous_friction: 0.1, seed: 7}
noise: {q_std_rad: 1e-5, qd_std_rad_s: 1e-3, seed: 3}
sim: {substeps: 8, base_rate_gain_Nms: 150, base_torque_limit_Nm: 40, link_damping: 0.04}
log_decimation: 5
)");
  EXPECT_EQ(s.description, "all keys");
  EXPECT_EQ(s.mode, BaseMode::kVelocity);
  EXPECT_EQ(s.controller, ControllerKind::kNaive);
  EXPECT_DOUBLE_EQ(s.duration_s, 12.5);
  EXPECT_NEAR(s.initial_q[7], -10.0 * M_PI / 180.0, 1e-15);
  ASSERT_TRUE(s.base_yaw_target_rad.has_value());
  EXPECT_NEAR(s.yawStepRad(), 50.0 * M_PI / 180.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.yaw_step_at_s, 2.0);
  ASSERT_TRUE(s.ee_target.has_value());
  EXPECT_NEAR(s.ee_target->T_W_target.translation().z(), 0.7, 1e-15);
  // rpy (180, 0, 90): the tool z axis points down.
  EXPECT_NEAR(s.ee_target->T_W_target.linear()(2, 2), -1.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.ee_target->start_s, 0.5);
  EXPECT_DOUBLE_EQ(s.ee_target->duration_s, 3.0);
  EXPECT_DOUBLE_EQ(s.admittance.inertia, 3.0);
  EXPECT_DOUBLE_EQ(s.admittance.damping, 20.0);
  ASSERT_TRUE(s.gains.has_value());
  EXPECT_EQ(s.gains->path, "gains");
  EXPECT_DOUBLE_EQ(s.model_error.mass_scale, 1.1);
  EXPECT_DOUBLE_EQ(s.model_error.inertia_scale, 0.9);
  EXPECT_DOUBLE_EQ(s.model_error.com_offset_m.y(), 0.01);
  EXPECT_DOUBLE_EQ(s.model_error.com_offset_random_m, 0.002);
  EXPECT_DOUBLE_EQ(s.model_error.friction, 0.5);
  EXPECT_DOUBLE_EQ(s.model_error.viscous_friction, 0.1);
  EXPECT_EQ(s.model_error.seed, 7u);
  EXPECT_FALSE(s.nominalModel());
  EXPECT_DOUBLE_EQ(s.noise.q_std_rad, 1e-5);
  EXPECT_DOUBLE_EQ(s.noise.qd_std_rad_s, 1e-3);
  EXPECT_EQ(s.noise.seed, 3u);
  EXPECT_EQ(*s.sim.substeps, 8);
  EXPECT_DOUBLE_EQ(*s.sim.base_rate_gain_Nms, 150.0);
  EXPECT_DOUBLE_EQ(*s.sim.base_torque_limit_Nm, 40.0);
  EXPECT_DOUBLE_EQ(*s.sim.link_damping, 0.04);
  EXPECT_EQ(s.log_decimation, 5);
}

TEST(Scenario, UnknownKeysAreNamed) {
  const std::string top = errorOf("mode: torque\nyaw_target_deg: 50\n");
  EXPECT_NE(top.find("test.yaml"), std::string::npos) << top;
  EXPECT_NE(top.find("yaw_target_deg"), std::string::npos) << top;
  EXPECT_NE(top.find("unknown key"), std::string::npos) << top;
  const std::string nested = errorOf("admittance: {M: 7.2, Damping: 64}\n");
  EXPECT_NE(nested.find("admittance.Damping"), std::string::npos) << nested;
  const std::string err = errorOf("model_error: {mass: 1.1}\n");
  EXPECT_NE(err.find("model_error.mass"), std::string::npos) << err;
  EXPECT_NE(errorOf("noise: {q_std: 1}\n").find("noise.q_std"), std::string::npos);
  EXPECT_NE(errorOf("sim: {dt: 1}\n").find("sim.dt"), std::string::npos);
}

TEST(Scenario, BadValuesNameTheField) {
  const std::string count = errorOf("initial_q_deg: [0, 0, 0]\n");
  EXPECT_NE(count.find("initial_q_deg"), std::string::npos) << count;
  EXPECT_NE(count.find("expected 8 values, got 3"), std::string::npos) << count;
  const std::string nan = errorOf("base_yaw_target_deg: .nan\n");
  EXPECT_NE(nan.find("base_yaw_target_deg"), std::string::npos) << nan;
  EXPECT_NE(nan.find("finite"), std::string::npos) << nan;
  const std::string nan_q = errorOf("initial_q_deg: [0, 0, .nan, 0, 0, 0, 0, 0]\n");
  EXPECT_NE(nan_q.find("initial_q_deg[2]"), std::string::npos) << nan_q;
  EXPECT_NE(errorOf("mode: velocity\n").find("mode"), std::string::npos);
  EXPECT_NE(errorOf("controller: pid\n").find("controller"), std::string::npos);
  EXPECT_NE(errorOf("duration_s: -1\n").find("duration_s"), std::string::npos);
  EXPECT_NE(errorOf("duration_s: abc\n").find("expected a number"), std::string::npos);
  EXPECT_NE(
      errorOf("duration_s: 2\nbase_yaw_target_deg: 5\nyaw_step_at_s: 3\n").find("yaw_step_at_s"),
      std::string::npos);
  EXPECT_NO_THROW(parse("duration_s: 0.5\n"));  // no step: nothing to apply
  EXPECT_NE(errorOf("log_decimation: 0\n").find("log_decimation"), std::string::npos);
  EXPECT_NE(errorOf("model_error: {mass_scale: 0}\n").find("mass_scale"), std::string::npos);
  EXPECT_NE(errorOf("admittance: {M: -7.2}\n").find("admittance.M"), std::string::npos);
  EXPECT_NE(errorOf("ee_target: {xyz: [0, 0], rpy_deg: [0, 0, 0]}\n").find("ee_target.xyz"),
            std::string::npos);
  EXPECT_NE(errorOf("ee_target: {xyz: [0, 0, 1]}\n").find("rpy_deg"), std::string::npos);
  EXPECT_NE(errorOf("[1, 2]\n").find("expected a map"), std::string::npos);
  EXPECT_NE(errorOf("").find("expected a map"), std::string::npos);
  EXPECT_NE(errorOf("gains: 5\n").find("gains"), std::string::npos);
}

TEST(Scenario, UrdfIsResolvedAgainstTheScenarioFolder) {
  const Scenario s = loadScenario(std::string(SAMFOV_SOURCE_DIR) +
                                  "/datasets/scenarios/coaxial_mount_torque.yaml");
  EXPECT_EQ(s.urdf_path,
            std::string(SAMFOV_SOURCE_DIR) + "/datasets/scenarios/sam_coaxial_mount.urdf");
  EXPECT_NE(errorOf("urdf: no_such_robot.urdf\n").find("urdf"), std::string::npos);
}

TEST(Scenario, MissingFileIsAnError) {
  try {
    loadScenario("/nonexistent/scenario.yaml");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scenario.yaml"), std::string::npos);
  }
}

TEST(Scenario, ShippedScenariosParse) {
  for (const char* name :
       {"fig3_torque", "fig4_admittance", "fig3_torque_naive", "fig4_admittance_naive",
        "model_error_torque", "model_error_torque_naive", "model_error_admittance",
        "model_error_admittance_naive", "long_run_60s", "coaxial_mount_torque",
        "coaxial_mount_torque_naive"}) {
    const std::string path =
        std::string(SAMFOV_SOURCE_DIR) + "/datasets/scenarios/" + name + ".yaml";
    SCOPED_TRACE(path);
    const Scenario s = loadScenario(path);
    EXPECT_TRUE(s.base_yaw_target_rad.has_value());
    EXPECT_NEAR(std::abs(s.yawStepRad()) * 180.0 / M_PI, 50.0, 1e-9);
  }
}

}  // namespace
}  // namespace samfov::mission

namespace samfov::mission {
namespace {

// The truth: realistic by default, `sim: {ideal: true}` the idealised loop, and every new key.
TEST(Scenario, TheTruthIsRealisticUnlessIdeal) {
  const Scenario real = parse("mode: torque\n");
  EXPECT_FALSE(real.sim.ideal);
  EXPECT_EQ(real.truth.command_latency_periods, 1);
  EXPECT_TRUE(real.truth.suspension.enabled);
  EXPECT_GT(real.truth.coulomb_friction_Nm[1], 0.0);
  const Scenario ideal = parse("sim: {ideal: true}\n");
  EXPECT_TRUE(ideal.sim.ideal);
  EXPECT_EQ(ideal.truth.command_latency_periods, 0);
  EXPECT_FALSE(ideal.truth.suspension.enabled);
  EXPECT_EQ(ideal.truth.coulomb_friction_Nm.norm(), 0.0);
  EXPECT_EQ(ideal.truth.qd_noise_std_rad_s, 0.0);
  // Keys after ideal: true apply on top of the idealised loop.
  const Scenario s = parse(R"(
sim:
  ideal: true
  control_period_s: 0.0005
  command_latency_periods: 2
  measurement_latency_periods: 1
  coulomb_friction_Nm: 0.4
  viscous_friction_Nms: [1, 2, 3, 4, 5, 6, 7]
  q_quantum_rad: 1.0e-5
  base_torque_lag_s: 0.05
  elastic_joints: {stiffness_Nm_rad: 5000, torque_bandwidth_hz: 50}
  platform: {suspended: true, cable_length_m: 2.0, torsion_stiffness_Nm_rad: 3,
             damper_force_limit_N: 10}
  imu: {tilt_noise_std_deg: 0.1, tilt_bias_deg: 0.2, rate_noise_std_deg_s: 0.3, seed: 4}
)");
  const SimParams& t = s.truth;
  EXPECT_DOUBLE_EQ(t.dt_s, 5e-4);
  EXPECT_EQ(t.command_latency_periods, 2);
  EXPECT_EQ(t.measurement_latency_periods, 1);
  EXPECT_DOUBLE_EQ(t.coulomb_friction_Nm[0], 0.0);
  EXPECT_DOUBLE_EQ(t.coulomb_friction_Nm[7], 0.4);
  EXPECT_DOUBLE_EQ(t.viscous_friction_Nms[1], 1.0);
  EXPECT_DOUBLE_EQ(t.viscous_friction_Nms[7], 7.0);
  EXPECT_DOUBLE_EQ(t.q_quantum_rad, 1e-5);
  EXPECT_DOUBLE_EQ(t.base_torque_lag_s, 0.05);
  EXPECT_TRUE(t.elastic.enabled);
  EXPECT_DOUBLE_EQ(t.elastic.stiffness_Nm_rad[6], 5000.0);
  EXPECT_DOUBLE_EQ(t.elastic.torque_bandwidth_hz, 50.0);
  EXPECT_TRUE(t.suspension.enabled);
  EXPECT_DOUBLE_EQ(t.suspension.cable_length_m, 2.0);
  EXPECT_DOUBLE_EQ(t.suspension.torsion_stiffness_Nm_rad, 3.0);
  EXPECT_DOUBLE_EQ(t.suspension.damper_force_limit_N, 10.0);
  EXPECT_NEAR(t.imu_tilt_noise_std_rad, 0.1 * M_PI / 180.0, 1e-15);
  EXPECT_NEAR(t.imu_tilt_bias_rad, 0.2 * M_PI / 180.0, 1e-15);
  EXPECT_NEAR(t.imu_rate_noise_std_rad_s, 0.3 * M_PI / 180.0, 1e-15);
  EXPECT_EQ(t.imu_seed, 4u);
}

TEST(Scenario, BadTruthKeysAreErrorsByName) {
  EXPECT_NE(errorOf("sim: {latency: 1}\n").find("latency"), std::string::npos);
  EXPECT_NE(errorOf("sim: {platform: {cable: 1}}\n").find("cable"), std::string::npos);
  EXPECT_NE(errorOf("sim: {imu: {bias: 1}}\n").find("bias"), std::string::npos);
  EXPECT_NE(errorOf("sim: {command_latency_periods: 40}\n").find("command_latency_periods"),
            std::string::npos);
  EXPECT_NE(errorOf("sim: {coulomb_friction_Nm: [1, 2]}\n").find("coulomb_friction_Nm"),
            std::string::npos);
  EXPECT_NE(errorOf("sim: {elastic_joints: {stiffness_Nm_rad: 0}}\n").find("stiffness_Nm_rad"),
            std::string::npos);
  EXPECT_NE(errorOf("sim: {control_period_s: 0.5}\n").find("control_period_s"), std::string::npos);
}

}  // namespace
}  // namespace samfov::mission
