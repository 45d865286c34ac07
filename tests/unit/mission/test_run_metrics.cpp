#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "samfov/mission/run_metrics.hpp"

namespace samfov::mission {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A synthetic run with known answers: a first-order yaw response to a 50 deg step at 1 s
// (time constant tau), an EE that sags statically by 0.5 mm and then oscillates with known
// amplitudes after the step.
struct Synthetic {
  double tau = 0.5;
  double step = 50.0 * kDeg;
  double t_step = 1.0;
  double amp_pos = 2e-3;
  double amp_rot = 0.3 * kDeg;
  double omega = 3.0;
  Eigen::Vector3d p_des{0.3, -0.1, 0.8};
  Eigen::Quaterniond q_des{Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())};
  Eigen::Vector3d sag{0.0, 0.0, -5e-4};

  StepSample at(double t) const {
    StepSample s;
    s.t = t;
    const double tr = std::max(0.0, t - t_step);
    const bool after = t >= t_step;
    s.q[0] = after ? step * (1.0 - std::exp(-tr / tau)) : 0.0;
    s.qd[0] = after ? step / tau * std::exp(-tr / tau) : 0.0;
    s.yaw_des = after ? step : 0.0;
    s.yaw_target = s.yaw_des;
    s.p_W_Ed = p_des;
    s.q_W_Ed = q_des;
    s.p_W_E = p_des + sag + Eigen::Vector3d(amp_pos * std::sin(omega * tr), 0.0, 0.0);
    s.q_W_E = q_des * Eigen::AngleAxisd(amp_rot * std::sin(omega * tr), Eigen::Vector3d::UnitY());
    s.tau = VectorN::Constant(std::cos(t));
    s.tau[5] = -3.0 * std::sin(t);
    s.status = t < 2.0 ? 0 : 1;
    s.lambda_offdiag_rel = 1e-13 * (1.0 + std::sin(t));
    return s;
  }
};

TEST(RunMetrics, KnownAnswersOfASyntheticRun) {
  const Synthetic syn;
  MetricsConfig config;
  config.yaw_step_at_s = syn.t_step;
  config.yaw_initial_rad = 0.0;
  config.yaw_target_rad = syn.step;
  RunMetrics metrics(config);
  const int steps = 10000;
  for (int k = 0; k <= steps; ++k) metrics.add(syn.at(1e-3 * k));
  StepSample bad = syn.at(10.0005);
  bad.finite = false;
  metrics.add(bad);
  const RunSummary s = metrics.summary(2.0);

  EXPECT_EQ(s.steps, steps + 2);
  EXPECT_EQ(s.nonfinite_count, 1);
  EXPECT_NEAR(s.real_time_factor, 10.0005 / 2.0, 1e-9);
  // 2 % band entered at tau ln(50); the sample grid is 1 ms.
  ASSERT_TRUE(s.yaw_settle_time_s.has_value());
  EXPECT_NEAR(*s.yaw_settle_time_s, syn.tau * std::log(50.0), 1.1e-3);
  ASSERT_TRUE(s.yaw_rise_time_s.has_value());
  EXPECT_NEAR(*s.yaw_rise_time_s, syn.tau * std::log(9.0), 2.1e-3);
  EXPECT_NEAR(s.yaw_overshoot_deg, 0.0, 1e-12);
  EXPECT_NEAR(s.yaw_final_deg, 50.0 * (1.0 - std::exp(-9.0 / syn.tau)), 1e-6);
  EXPECT_NEAR(s.yaw_step_deg, 50.0, 1e-12);
  EXPECT_NEAR(s.yaw_rate_peak_deg_s, 50.0 / syn.tau, 1e-9);

  EXPECT_NEAR(s.ee_pos_dev_max_m, syn.amp_pos, 1e-8);
  EXPECT_NEAR(s.ee_pos_dev_final_m, syn.amp_pos * std::abs(std::sin(syn.omega * 9.0)), 1e-9);
  EXPECT_NEAR(s.ee_rot_dev_max_deg, 0.3, 1e-6);
  EXPECT_NEAR(s.ee_pos_dev_static_m, 5e-4, 1e-12);
  EXPECT_NEAR(s.ee_pos_dev_static_max_m, 5e-4, 1e-12);
  EXPECT_NEAR(s.ee_rot_dev_static_deg, 0.0, 1e-6);
  EXPECT_NEAR(s.ee_pos_err_max_m, std::hypot(syn.amp_pos, 5e-4), 1e-8);

  EXPECT_NEAR(s.tau_abs_max[0], 1.0, 1e-12);
  EXPECT_NEAR(s.tau_abs_max[5], 3.0, 1e-6);
  ASSERT_EQ(s.status_counts.size(), 2u);
  EXPECT_EQ(s.status_counts.at(0), 2000);
  EXPECT_EQ(s.status_counts.at(1), steps + 1 - 2000);
  EXPECT_NEAR(s.lambda_offdiag_max_rel, 2e-13, 1e-16);
}

TEST(RunMetrics, UnsettledYawHasNoSettleTime) {
  Synthetic syn;
  syn.tau = 5.0;  // 2 % needs 19.6 s; the run lasts 4 s
  MetricsConfig config;
  config.yaw_target_rad = syn.step;
  RunMetrics metrics(config);
  for (int k = 0; k <= 4000; ++k) metrics.add(syn.at(1e-3 * k));
  EXPECT_FALSE(metrics.summary(1.0).yaw_settle_time_s.has_value());
}

TEST(RunMetrics, LeavingTheBandAgainResetsTheSettleTime) {
  MetricsConfig config;
  config.yaw_target_rad = 1.0;
  RunMetrics metrics(config);
  for (int k = 0; k <= 5000; ++k) {
    StepSample s;
    s.t = 1e-3 * k;
    s.q[0] = s.t < 1.0 ? 0.0 : (s.t < 2.0 ? 1.0 : (s.t < 3.0 ? 0.9 : 1.01));
    metrics.add(s);
  }
  const RunSummary s = metrics.summary(1.0);
  ASSERT_TRUE(s.yaw_settle_time_s.has_value());
  EXPECT_NEAR(*s.yaw_settle_time_s, 2.0, 1e-9);
}

TEST(RunMetrics, SummaryJsonHasTheRequiredKeys) {
  const Synthetic syn;
  MetricsConfig config;
  config.yaw_target_rad = syn.step;
  RunMetrics metrics(config);
  for (int k = 0; k <= 3000; ++k) metrics.add(syn.at(1e-3 * k));
  const std::string path =
      (std::filesystem::temp_directory_path() / "samfov_test_summary.json").string();
  writeSummaryJson(path, metrics.summary(0.5),
                   [](int code) { return code == 0 ? std::string("ok") : std::string("other"); },
                   {{"mode", "torque"}});
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in);
  for (const char* key :
       {"ee_pos_dev_max_m", "ee_pos_dev_final_m", "ee_pos_dev_static_m", "ee_rot_dev_max_deg",
        "yaw_final_deg", "yaw_settle_time_s", "tau_abs_max", "nonfinite_count", "status_counts",
        "lambda_offdiag_max_rel", "real_time_factor"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["mode"], "torque");
  EXPECT_EQ(j["tau_abs_max"].size(), 8u);
  EXPECT_EQ(j["status_counts"]["ok"], 2000);
  EXPECT_EQ(j["status_counts"]["other"], 1001);
  EXPECT_TRUE(j["yaw_settle_time_s"].is_number());
  std::filesystem::remove(path);
}

TEST(RunMetrics, RotationDeviationIsSignInvariant) {
  const Eigen::Quaterniond a(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Quaterniond b = a * Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitZ());
  const Eigen::Quaterniond b_neg(-b.w(), -b.x(), -b.y(), -b.z());
  EXPECT_NEAR(rotationDeviationDeg(a, b), 0.01 / kDeg, 1e-9);
  EXPECT_NEAR(rotationDeviationDeg(a, b_neg), 0.01 / kDeg, 1e-9);
}

}  // namespace
}  // namespace samfov::mission
