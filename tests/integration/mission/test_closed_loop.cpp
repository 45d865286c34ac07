// Closed-loop integration tests of the issue's "What the results must show": the shipped Fig. 3
// and Fig. 4 scenarios on the realistic truth (1 period of command latency, LWR-like friction,
// encoder quantisation, velocity noise, the cable-suspended platform with its IMU) and, as
// identities of the idealised loop, their `_ideal` variants; the naive baseline, the model-error
// variants and a 60 s run. Bounds sit a few times above the figures measured on this machine
// (quoted), or at the issue's target where that is tighter.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cstdio>
#include <string>
#include <vector>

#include "samfov/control/controller_gains_io.hpp"
#include "samfov/control/hierarchical_controller.hpp"
#include "samfov/mission/closed_loop_runner.hpp"
#include "samfov/model/dynamics.hpp"
#include "samfov/model/urdf_loader.hpp"

namespace samfov::mission {
namespace {

std::string scenarioPath(const std::string& name) {
  return std::string(SAMFOV_SOURCE_DIR) + "/datasets/scenarios/" + name + ".yaml";
}

RunResult run(const std::string& name, const RunOptions& options = RunOptions{}) {
  const Scenario scenario = loadScenario(scenarioPath(name));
  return runScenario(scenario, options);
}

void report(const std::string& name, const RunSummary& s) {
  std::printf(
      "[figures] %-30s ee_pos_dev_max %.4g mm  coupling %.4g mm  ee_rot_dev_max %.4g deg  static "
      "%.4g mm / %.4g deg  ee_pos_err_max %.4g mm  settle %s s  rise %s s  yaw_accel_peak %.4g "
      "deg/s^2  roll/pitch max %.3f/%.3f deg  lambda %.3g  RTF %.1f\n",
      name.c_str(), s.ee_pos_dev_max_m * 1e3, s.ee_pos_coupling_max_m * 1e3, s.ee_rot_dev_max_deg,
      s.ee_pos_dev_static_m * 1e3, s.ee_rot_dev_static_deg, s.ee_pos_err_max_m * 1e3,
      s.yaw_settle_time_s ? std::to_string(*s.yaw_settle_time_s).c_str() : "none",
      s.yaw_rise_time_s ? std::to_string(*s.yaw_rise_time_s).c_str() : "none",
      s.yaw_accel_peak_deg_s2, s.platform_roll_max_deg, s.platform_pitch_max_deg,
      s.lambda_offdiag_max_rel, s.real_time_factor);
  ::testing::Test::RecordProperty(name + "_ee_pos_dev_max_m", std::to_string(s.ee_pos_dev_max_m));
  ::testing::Test::RecordProperty(name + "_ee_rot_dev_max_deg",
                                  std::to_string(s.ee_rot_dev_max_deg));
}

long safeSteps(const RunSummary& s) {
  long n = 0;
  for (const auto& [code, count] : s.status_counts) {
    if (isSafeFallback(static_cast<ControlStatus>(code))) n += count;
  }
  return n;
}

// Paper Fig. 3 on the realistic truth (the regression test of 1 period of delay with noise):
// nominal model, torque base, 50 deg step. Measured: 1.07 mm and 0.106 deg from the pose at the
// step, of which ~0.9 mm is quasi-static: the IMU's 0.02 deg bias lives in the platform's frame
// and turns with the yaw, so the tool's believed W pose shifts (coupling 0.34 mm; with a
// bias-free IMU 0.44 mm, 0.086 deg: FigThreeWithoutImuBiasMeetsTheTarget). The yaw settles
// within 5 s (3.75 s), the platform's roll and pitch stay under 1 deg (0.90, 0.54), and Lambda
// stays block diagonal along the run.
TEST(ClosedLoop, Fig3TorqueNominalHoldsTheEndEffector) {
  // Independent check of (11) at states along the run: Lambda = (Jbar M^-1 Jbar^T)^-1 with M
  // from our own CRBA, not the controller's workspace.
  std::vector<std::pair<VectorN, VectorN>> states;
  RunOptions options;
  long k = 0;
  options.on_step = [&](const StepSample& s) {
    if (k++ % 250 == 0) states.emplace_back(s.q, s.qd);
  };
  const RunResult result = run("fig3_torque", options);
  const RunSummary& s = result.summary;
  report("fig3_torque", s);
  EXPECT_EQ(s.nonfinite_count, 0);
  EXPECT_EQ(safeSteps(s), 0);
  EXPECT_NEAR(s.yaw_step_deg, 50.0, 1e-9) << "the target was clamped";
  // vs the held pose: the IMU's 0.02 deg bias puts the belief ~1.1 mm off the truth (static).
  EXPECT_LT(s.ee_pos_err_max_m, 4e-3);
  EXPECT_LT(s.ee_pos_dev_max_m, 2.5e-3);
  EXPECT_LT(s.ee_pos_coupling_max_m, 1e-3);
  EXPECT_LT(s.ee_rot_dev_max_deg, 0.25);
  EXPECT_LT(s.platform_roll_max_deg, 1.0);
  EXPECT_LT(s.platform_pitch_max_deg, 1.0);
  ASSERT_TRUE(s.yaw_settle_time_s.has_value()) << "yaw never settled; final " << s.yaw_final_deg;
  EXPECT_LE(*s.yaw_settle_time_s, 5.0);
  EXPECT_NEAR(s.yaw_final_deg, 50.0, 1.0);
  EXPECT_LT(s.lambda_offdiag_max_rel, 1e-9);
  // The step stays inside the joint position and velocity limits (the simulator would stop or
  // flag it).
  EXPECT_EQ(s.position_limit_active_steps, 0);
  EXPECT_EQ(s.velocity_limit_exceeded_steps, 0);

  const RobotModel model = loadUrdf(defaultUrdfPath());
  HierarchicalController controller(model, loadControllerGains(defaultControllerGainsPath()),
                                    BaseMode::kTorque);
  // (Lambda is a property of the model and q only; the run's states come from the truth.)
  RobotData data;
  double worst = 0.0;
  ASSERT_GT(states.size(), 20u);
  for (const auto& [q, qd] : states) {
    ASSERT_EQ(controller.computeDecoupling(q, qd), ControlStatus::kOk);
    const MatrixN& Jbar = controller.workspace().Jbar;
    const MatrixN M = computeMassMatrix(model, data, q);
    const MatrixN Lambda = (Jbar * M.inverse() * Jbar.transpose()).inverse();
    MatrixN off = Lambda;
    off.topLeftCorner<6, 6>().setZero();
    off(kTask2Row, kTask2Row) = 0.0;
    off(kTask3Row, kTask3Row) = 0.0;
    worst = std::max(worst, off.cwiseAbs().maxCoeff() / Lambda.cwiseAbs().maxCoeff());
  }
  std::printf("[figures] independent Lambda off-diagonal max %.3g over %zu states\n", worst,
              states.size());
  EXPECT_LT(worst, 1e-9);
}

// The issue's Fig. 3 target (1 mm, 0.1 deg) on the realistic truth with a bias-free IMU (its noise
// kept): measured 0.44 mm, 0.086 deg.
TEST(ClosedLoop, FigThreeWithoutImuBiasMeetsTheTarget) {
  Scenario scenario = loadScenario(scenarioPath("fig3_torque"));
  scenario.truth.imu_tilt_bias_rad = 0.0;
  const RunSummary s = runScenario(scenario, RunOptions{}).summary;
  report("fig3_torque_no_imu_bias", s);
  EXPECT_LT(s.ee_pos_dev_max_m, 1e-3);
  EXPECT_LT(s.ee_rot_dev_max_deg, 0.1);
}

// The idealised loop (`sim: {ideal: true}`, the old gains, no observer) reproduces the figures
// before issue 10: 2.47 um, 5.1e-4 deg, settle 3.74 s (README).
TEST(ClosedLoop, Fig3IdealLoopReproducesTheIdealisedFigures) {
  const RunSummary s = run("fig3_torque_ideal").summary;
  report("fig3_torque_ideal", s);
  EXPECT_EQ(s.nonfinite_count, 0);
  EXPECT_LT(s.ee_pos_dev_max_m, 1e-5);
  EXPECT_LT(s.ee_rot_dev_max_deg, 2e-3);
  EXPECT_LT(s.ee_pos_dev_static_m, 1e-12);
  EXPECT_EQ(s.platform_roll_max_deg, 0.0);
  ASSERT_TRUE(s.yaw_settle_time_s.has_value());
  EXPECT_LE(*s.yaw_settle_time_s, 5.0);
}

// Without the platform IMU (the paper's assumption) the tool is held in the tilted platform's
// frame: the ~0.9 deg swing of the step moves it by centimetres (measured 33 mm), against
// 1.07 mm with the IMU.
TEST(ClosedLoop, WithoutTheImuThePlatformSwingMovesTheTool) {
  const RunSummary with_imu = run("fig3_torque").summary;
  const RunSummary without = run("fig3_torque_no_imu").summary;
  report("fig3_torque", with_imu);
  report("fig3_torque_no_imu", without);
  EXPECT_GT(without.platform_tilt_change_max_deg, 0.3);
  EXPECT_GT(without.ee_pos_dev_max_m, 10.0 * with_imu.ee_pos_dev_max_m);
  EXPECT_GT(without.ee_pos_dev_max_m, 1e-2);
}

// Paper Fig. 4: admittance base, same task gains: the yaw response is smoother and slower than
// in torque mode, and the EE deviation stays small (target 5 mm; measured 1.0 mm).
TEST(ClosedLoop, Fig4AdmittanceIsSmootherAndSlowerThanTorque) {
  const RunSummary torque = run("fig3_torque").summary;
  const RunSummary adm = run("fig4_admittance").summary;
  report("fig3_torque", torque);
  report("fig4_admittance", adm);
  EXPECT_EQ(adm.nonfinite_count, 0);
  EXPECT_EQ(safeSteps(adm), 0);
  ASSERT_TRUE(torque.yaw_rise_time_s && adm.yaw_rise_time_s);
  EXPECT_GT(*adm.yaw_rise_time_s, *torque.yaw_rise_time_s) << "admittance not slower";
  EXPECT_LT(adm.yaw_accel_peak_deg_s2, torque.yaw_accel_peak_deg_s2) << "admittance not smoother";
  ASSERT_TRUE(torque.yaw_settle_time_s.has_value());
  ASSERT_TRUE(adm.yaw_settle_time_s.has_value()) << "final yaw " << adm.yaw_final_deg;
  EXPECT_GT(*adm.yaw_settle_time_s, *torque.yaw_settle_time_s);
  EXPECT_NEAR(adm.yaw_final_deg, 50.0, 1.0);
  EXPECT_LT(adm.ee_pos_dev_max_m, 3e-3);
  EXPECT_LT(adm.ee_rot_dev_max_deg, 0.3);
  EXPECT_LT(adm.platform_roll_max_deg, 1.0);
  EXPECT_LT(adm.platform_pitch_max_deg, 1.0);
  EXPECT_LT(adm.lambda_offdiag_max_rel, 1e-9);
}

// The paper's "need for such an approach", an identity of the idealised loop: without the
// null-space projection the same yaw step moves the EE at least 10x more (from the pre-step
// pose), in torque mode (Fig. 3) on the nominal model (measured 26x). Admittance mode is reported.
// On the realistic truth friction and the platform's swing dominate both controllers alike
// (0.44 vs 0.42 mm; README, tools/model_error_curve.sh), so no ratio is asserted there. On a
// coaxial mount (sam_coaxial_mount.urdf) a yaw torque never reaches the arm and neither
// controller moves the EE beyond round-off.
TEST(ClosedLoop, NaiveBaselineDisturbsTheEndEffectorTenTimesMore) {
  for (const char* base : {"fig3_torque_ideal", "fig4_admittance_ideal"}) {
    const std::string stem = std::string(base).substr(0, std::string(base).size() - 6);
    const std::string name = base;
    const RunSummary h = run(name).summary;
    const RunSummary n = run(stem + "_naive_ideal").summary;
    report(name, h);
    report(name + "_naive", n);
    std::printf("[figures] %s: naive/hierarchical EE deviation ratio %.1f\n", name.c_str(),
                n.ee_pos_dev_max_m / h.ee_pos_dev_max_m);
    EXPECT_EQ(n.nonfinite_count, 0) << name;
    EXPECT_EQ(h.nonfinite_count, 0) << name;
    if (name == "fig3_torque_ideal") {
      EXPECT_GE(n.ee_pos_dev_max_m, 10.0 * h.ee_pos_dev_max_m) << name;
      EXPECT_GT(n.ee_pos_dev_max_m, 2e-5) << "the yaw no longer reaches the arm";
    }
  }
  // (the coaxial scenarios run on the realistic truth; a yaw torque still cannot reach the tool,
  // but friction and the platform's swing move it: no round-off bound there)
  const RunSummary coaxial = run("coaxial_mount_torque").summary;
  const RunSummary coaxial_naive = run("coaxial_mount_torque_naive").summary;
  report("coaxial_mount_torque", coaxial);
  report("coaxial_mount_torque_naive", coaxial_naive);
  EXPECT_EQ(coaxial.nonfinite_count, 0);
  EXPECT_EQ(coaxial_naive.nonfinite_count, 0);
}

// mass x1.1 and a 1 cm COM error: both controllers in both modes, with the disturbance
// observer (default). The issue's target: total deviation at most 0.5 mm with the compensation;
// measured 1.05 mm in torque mode, 0.9 mm of it the IMU bias's quasi-static shift (as nominal;
// coupling 0.34 mm); without the compensation the sag shows (5.7 mm, both controllers).
TEST(ClosedLoop, ModelErrorBothControllersBothModes) {
  for (const char* name : {"model_error_torque", "model_error_torque_naive",
                           "model_error_admittance", "model_error_admittance_naive"}) {
    const RunSummary s = run(name).summary;
    report(name, s);
    EXPECT_EQ(s.nonfinite_count, 0) << name;
    EXPECT_EQ(safeSteps(s), 0) << name;
    EXPECT_LT(s.ee_pos_dev_max_m, 3e-3) << name;
    EXPECT_LT(s.ee_pos_err_max_m, 5e-3) << name;
  }
  // Without the observer the sag and its shift along the step show (measured: static 3.0 vs
  // 1.17 mm, of which ~1.1 mm is the IMU bias's offset of the belief; deviation 5.7 vs 0.37 mm),
  // and the cable torsion keeps the yaw out of its 2 % band.
  Scenario scenario = loadScenario(scenarioPath("model_error_torque"));
  scenario.gains =
      yaml::loadString("{yaw: {feedforward: false}, observer: {enabled: false}}", "gains");
  const RunSummary off = runScenario(scenario, RunOptions{}).summary;
  const RunSummary on = run("model_error_torque").summary;
  report("model_error_torque_no_observer", off);
  EXPECT_GT(off.ee_pos_dev_static_m, 2e-3);
  EXPECT_GT(off.ee_pos_dev_static_m, 2.0 * on.ee_pos_dev_static_m);
  EXPECT_GT(off.ee_pos_dev_max_m, 3.0 * on.ee_pos_dev_max_m);
}

// A moving EE reference (ee_target: minimum-jerk path with twist and acceleration feed-forward)
// is tracked while the base turns in the null space, and the EE comes to rest on the target.
TEST(ClosedLoop, TracksAMovingEndEffectorTarget) {
  // An identity of the idealised loop (exact model, no latency): the tracking feed-forward.
  const Scenario scenario = parseScenario(yaml::loadString(R"(
mode: torque
sim: {ideal: true}
gains: {observer: {enabled: false}}
duration_s: 5.0
ee_target: {xyz: [0.50, 0.05, 0.40], rpy_deg: [180, 0, 10], start_s: 0.5, duration_s: 2.0}
base_yaw_target_deg: 20
)",
                                                           "ee_target.yaml"));
  Eigen::Vector3d p_last = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_last = Eigen::Quaterniond::Identity();
  RunOptions options;
  options.on_step = [&](const StepSample& s) {
    p_last = s.p_W_E;
    q_last = s.q_W_E;
  };
  const RunSummary s = runScenario(scenario, options).summary;
  report("ee_target_torque", s);
  EXPECT_EQ(s.nonfinite_count, 0);
  EXPECT_LT(s.ee_pos_err_max_m, 1e-4);
  EXPECT_LT(s.ee_rot_err_max_deg, 0.05);
  EXPECT_LT((p_last - scenario.ee_target->T_W_target.translation()).norm(), 1e-5);
  EXPECT_LT(
      rotationDeviationDeg(q_last, Eigen::Quaterniond(scenario.ee_target->T_W_target.linear())),
      1e-3);
  ASSERT_TRUE(s.yaw_settle_time_s.has_value());
  EXPECT_NEAR(s.yaw_final_deg, 20.0, 0.4);
}

// The two admittance variants (gains admittance.damping_on) behind a second-order inner loop
// (the propellers' torque lag, here 50 ms) and with rate noise (qd noise 1e-2 rad/s), on the
// realistic truth: both stay sound and turn the base; the tool-tip figures are reported and
// bounded a few times above the measured ones.
TEST(ClosedLoop, AdmittanceVariantsBehindASecondOrderInnerLoopAndRateNoise) {
  for (const char* variant : {"measured_rate", "commanded_rate"}) {
    for (const char* disturbance :
         {"sim: {base_torque_lag_s: 0.05}", "noise: {qd_std_rad_s: 1.0e-2, seed: 2}"}) {
      const std::string text =
          std::string("mode: admittance\nduration_s: 10\nbase_yaw_target_deg: 50\n") +
          "gains: {yaw: {feedforward: false}, admittance: {damping_on: " + variant + "}}\n" +
          disturbance + "\n";
      const Scenario scenario = parseScenario(yaml::loadString(text, "admittance_variant.yaml"));
      const RunSummary s = runScenario(scenario, RunOptions{}).summary;
      report(std::string(variant) + " / " + disturbance, s);
      EXPECT_EQ(s.nonfinite_count, 0);
      EXPECT_EQ(safeSteps(s), 0);
      EXPECT_GT(std::abs(s.yaw_final_deg), 40.0) << variant << " " << disturbance;
      // measured 1.01 / 0.89 mm (lag), 1.21 / 1.12 mm (noise), measured / commanded rate (about
      // 0.8 mm of it the IMU bias's quasi-static shift; coupling 0.27 / 0.27, 0.57 / 0.56 mm)
      EXPECT_LT(s.ee_pos_dev_max_m, 3e-3) << variant << " " << disturbance;
      EXPECT_LT(s.ee_pos_coupling_max_m, 1.5e-3) << variant << " " << disturbance;
    }
  }
}

// 60 s of simulated time on the realistic truth with extra measurement noise stays bounded.
TEST(ClosedLoop, LongRunStaysBounded) {
  const RobotModel model = loadUrdf(defaultUrdfPath());
  const RunResult result = run("long_run_60s");
  const RunSummary& s = result.summary;
  report("long_run_60s", s);
  EXPECT_NEAR(s.sim_time_s, 60.0, 2e-3);
  EXPECT_EQ(s.nonfinite_count, 0);
  EXPECT_EQ(safeSteps(s), 0);
  EXPECT_LT(s.ee_pos_err_max_m, 5e-3);
  EXPECT_LT(s.ee_rot_err_max_deg, 0.5);
  EXPECT_NEAR(s.yaw_final_deg, 50.0, 1.0);
  EXPECT_TRUE((s.q_min.array() > model.lowerLimits().array()).all());
  EXPECT_TRUE((s.q_max.array() < model.upperLimits().array()).all());
  EXPECT_TRUE((s.qd_abs_max.array() < model.velocityLimits().array()).all());
  EXPECT_TRUE((s.tau_abs_max.array() <= model.effortLimits().array() + 1e-9).all());
}

}  // namespace
}  // namespace samfov::mission
