#include "samfov/mission/run_metrics.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "samfov/core/error.hpp"

namespace samfov::mission {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

nlohmann::json jsonNumber(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

nlohmann::json jsonOptional(const std::optional<double>& value) {
  return value ? jsonNumber(*value) : nlohmann::json(nullptr);
}

nlohmann::json jsonVector(const VectorN& v) {
  nlohmann::json out = nlohmann::json::array();
  for (int i = 0; i < kDof; ++i) out.push_back(jsonNumber(v[i]));
  return out;
}

}  // namespace

double rotationDeviationDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const double c = std::min(1.0, std::abs(a.normalized().dot(b.normalized())));
  return 2.0 * std::acos(c) * kRadToDeg;
}

RunMetrics::RunMetrics(const MetricsConfig& config) : config_(config) {
  config_.accel_window_steps =
      std::clamp(config_.accel_window_steps, 1, static_cast<int>(qd0_ring_.size()) - 1);
  sum_.yaw_step_deg = (config_.yaw_target_rad - config_.yaw_initial_rad) * kRadToDeg;
  sum_.has_lambda = config_.track_lambda;
  sum_.yaw_step_at_s = config_.yaw_step_at_s;
  sum_.yaw_target_deg = config_.yaw_target_rad * kRadToDeg;
}

void RunMetrics::add(const StepSample& s) {
  ++sum_.steps;
  sum_.sim_time_s = s.t;
  if (!s.finite) {
    ++sum_.nonfinite_count;
    last_ = s;
    return;
  }
  ++sum_.status_counts[s.status];
  sum_.tau_abs_max = sum_.tau_abs_max.cwiseMax(s.tau.cwiseAbs());
  sum_.q_min = sum_.q_min.cwiseMin(s.q);
  sum_.q_max = sum_.q_max.cwiseMax(s.q);
  sum_.qd_abs_max = sum_.qd_abs_max.cwiseMax(s.qd.cwiseAbs());
  sum_.lambda_offdiag_max_rel = std::max(sum_.lambda_offdiag_max_rel, s.lambda_offdiag_rel);
  sum_.platform_roll_max_deg =
      std::max(sum_.platform_roll_max_deg, std::abs(s.platform_roll) * kRadToDeg);
  sum_.platform_pitch_max_deg =
      std::max(sum_.platform_pitch_max_deg, std::abs(s.platform_pitch) * kRadToDeg);

  const double pos_err = (s.p_W_E - s.p_W_Ed).norm();
  const double rot_err = rotationDeviationDeg(s.q_W_E, s.q_W_Ed);
  sum_.ee_pos_err_max_m = std::max(sum_.ee_pos_err_max_m, pos_err);
  sum_.ee_rot_err_max_deg = std::max(sum_.ee_rot_err_max_deg, rot_err);

  const bool after_step = s.t >= config_.yaw_step_at_s - 1e-9;
  if (!after_step) {
    sum_.ee_pos_dev_static_max_m = std::max(sum_.ee_pos_dev_static_max_m, pos_err);
  } else {
    if (!have_step_pose_) {
      have_step_pose_ = true;
      p_step_ = s.p_W_E;
      q_step_ = s.q_W_E;
      sum_.ee_pos_dev_static_m = pos_err;
      sum_.ee_rot_dev_static_deg = rot_err;
      sum_.ee_pos_dev_static_max_m = std::max(sum_.ee_pos_dev_static_max_m, pos_err);
      roll_step_ = s.platform_roll;
      pitch_step_ = s.platform_pitch;
    }
    // Every step of the first hour (3.6e6 samples at most), then every 10th.
    if (after_step_count_++ < 3600000 || after_step_count_ % 10 == 0) {
      trajectory_.push_back({s.q[0], s.p_W_E});
    }
    sum_.platform_tilt_change_max_deg = std::max(
        sum_.platform_tilt_change_max_deg,
        std::hypot(s.platform_roll - roll_step_, s.platform_pitch - pitch_step_) * kRadToDeg);
    const double pos_dev = (s.p_W_E - p_step_).norm();
    const double rot_dev = rotationDeviationDeg(s.q_W_E, q_step_);
    sum_.ee_pos_dev_max_m = std::max(sum_.ee_pos_dev_max_m, pos_dev);
    sum_.ee_rot_dev_max_deg = std::max(sum_.ee_rot_dev_max_deg, rot_dev);
    sum_.ee_pos_dev_final_m = pos_dev;
    sum_.ee_rot_dev_final_deg = rot_dev;

    // Yaw response to the step.
    const double step = config_.yaw_target_rad - config_.yaw_initial_rad;
    const double yaw = s.q[0];
    const double band = config_.settle_band_rel * std::abs(step);
    const bool inside = std::abs(yaw - config_.yaw_target_rad) <= band;
    if (inside && !in_band_) t_entered_band_ = s.t;
    in_band_ = inside;
    if (step != 0.0) {
      const double progress = (yaw - config_.yaw_initial_rad) / step;  // 0 -> 1
      if (!t_10_ && progress >= 0.1) t_10_ = s.t;
      if (!t_90_ && progress >= 0.9) t_90_ = s.t;
      sum_.yaw_overshoot_deg =
          std::max(sum_.yaw_overshoot_deg, (progress - 1.0) * std::abs(step) * kRadToDeg);
    }
  }

  // Peaks of the yaw rate and acceleration (difference of qd0 over a short window).
  sum_.yaw_rate_peak_deg_s = std::max(sum_.yaw_rate_peak_deg_s, std::abs(s.qd[0]) * kRadToDeg);
  const std::size_t n = qd0_ring_.size();
  const std::size_t slot = static_cast<std::size_t>(count_) % n;
  qd0_ring_[slot] = s.qd[0];
  t_ring_[slot] = s.t;
  if (count_ >= config_.accel_window_steps) {
    const std::size_t old = static_cast<std::size_t>(count_ - config_.accel_window_steps) % n;
    const double dt = s.t - t_ring_[old];
    if (dt > 0.0) {
      const double accel = (s.qd[0] - qd0_ring_[old]) / dt;
      sum_.yaw_accel_peak_deg_s2 =
          std::max(sum_.yaw_accel_peak_deg_s2, std::abs(accel) * kRadToDeg);
    }
  }
  if (count_ > 0 && s.t > prev_t_) {
    const double rate = (s.yaw_des - prev_yaw_des_) / (s.t - prev_t_);
    sum_.yaw_des_rate_peak_deg_s =
        std::max(sum_.yaw_des_rate_peak_deg_s, std::abs(rate) * kRadToDeg);
  }
  prev_yaw_des_ = s.yaw_des;
  prev_t_ = s.t;
  ++count_;
  last_ = s;
}

RunSummary RunMetrics::summary(double wall_time_s) const {
  RunSummary out = sum_;
  out.wall_time_s = wall_time_s;
  out.real_time_factor = wall_time_s > 0.0 ? out.sim_time_s / wall_time_s : 0.0;
  out.yaw_final_deg = last_.q[0] * kRadToDeg;
  if (in_band_ && t_entered_band_) {
    out.yaw_settle_time_s = std::max(0.0, *t_entered_band_ - config_.yaw_step_at_s);
  }
  if (t_10_ && t_90_) out.yaw_rise_time_s = *t_90_ - *t_10_;
  if (!trajectory_.empty()) {
    const TrajectoryPoint& first = trajectory_.front();
    const TrajectoryPoint& final = trajectory_.back();
    const double yaw_span = final.yaw - first.yaw;
    out.ee_pos_coupling_max_m = 0.0;
    for (const TrajectoryPoint& point : trajectory_) {
      const double progress = std::abs(yaw_span) > 1e-9
                                  ? std::clamp((point.yaw - first.yaw) / yaw_span, 0.0, 1.0)
                                  : 0.0;
      const Eigen::Vector3d p_qs = first.p + progress * (final.p - first.p);
      out.ee_pos_coupling_max_m = std::max(out.ee_pos_coupling_max_m, (point.p - p_qs).norm());
    }
  }
  return out;
}

void writeSummaryJson(const std::string& path, const RunSummary& s,
                      const std::function<std::string(int)>& status_name,
                      const std::map<std::string, std::string>& extra) {
  nlohmann::json j;
  for (const auto& [key, value] : extra) j[key] = value;
  j["steps"] = s.steps;
  j["sim_time_s"] = jsonNumber(s.sim_time_s);
  j["wall_time_s"] = jsonNumber(s.wall_time_s);
  j["real_time_factor"] = jsonNumber(s.real_time_factor);
  j["ee_pos_dev_max_m"] = jsonNumber(s.ee_pos_dev_max_m);
  j["ee_pos_dev_final_m"] = jsonNumber(s.ee_pos_dev_final_m);
  j["ee_rot_dev_max_deg"] = jsonNumber(s.ee_rot_dev_max_deg);
  j["ee_rot_dev_final_deg"] = jsonNumber(s.ee_rot_dev_final_deg);
  j["ee_pos_dev_static_m"] = jsonNumber(s.ee_pos_dev_static_m);
  j["ee_pos_dev_static_max_m"] = jsonNumber(s.ee_pos_dev_static_max_m);
  j["ee_rot_dev_static_deg"] = jsonNumber(s.ee_rot_dev_static_deg);
  j["ee_pos_err_max_m"] = jsonNumber(s.ee_pos_err_max_m);
  j["ee_rot_err_max_deg"] = jsonNumber(s.ee_rot_err_max_deg);
  j["yaw_step_at_s"] = jsonNumber(s.yaw_step_at_s);
  j["yaw_target_deg"] = jsonNumber(s.yaw_target_deg);
  j["yaw_step_deg"] = jsonNumber(s.yaw_step_deg);
  j["yaw_final_deg"] = jsonNumber(s.yaw_final_deg);
  j["yaw_settle_time_s"] = jsonOptional(s.yaw_settle_time_s);
  j["yaw_rise_time_s"] = jsonOptional(s.yaw_rise_time_s);
  j["yaw_overshoot_deg"] = jsonNumber(s.yaw_overshoot_deg);
  j["yaw_rate_peak_deg_s"] = jsonNumber(s.yaw_rate_peak_deg_s);
  j["yaw_accel_peak_deg_s2"] = jsonNumber(s.yaw_accel_peak_deg_s2);
  j["yaw_des_rate_peak_deg_s"] = jsonNumber(s.yaw_des_rate_peak_deg_s);
  j["tau_abs_max"] = jsonVector(s.tau_abs_max);
  j["q_min_deg"] = jsonVector(s.q_min * kRadToDeg);
  j["q_max_deg"] = jsonVector(s.q_max * kRadToDeg);
  j["qd_abs_max"] = jsonVector(s.qd_abs_max);
  j["nonfinite_count"] = s.nonfinite_count;
  j["position_limit_active_steps"] = s.position_limit_active_steps;
  j["velocity_limit_exceeded_steps"] = s.velocity_limit_exceeded_steps;
  nlohmann::json counts = nlohmann::json::object();
  for (const auto& [code, count] : s.status_counts) {
    counts[status_name ? status_name(code) : std::to_string(code)] = count;
  }
  j["status_counts"] = counts;
  j["ee_pos_coupling_max_m"] = jsonNumber(s.ee_pos_coupling_max_m);
  j["platform_roll_max_deg"] = jsonNumber(s.platform_roll_max_deg);
  j["platform_pitch_max_deg"] = jsonNumber(s.platform_pitch_max_deg);
  j["platform_tilt_change_max_deg"] = jsonNumber(s.platform_tilt_change_max_deg);
  j["lambda_offdiag_max_rel"] =
      s.has_lambda ? jsonNumber(s.lambda_offdiag_max_rel) : nlohmann::json(nullptr);

  std::ofstream out(path);
  if (!out) throw Error(path, "cannot open summary file for writing");
  out << j.dump(2) << '\n';
  if (!out) throw Error(path, "write failed");
}

}  // namespace samfov::mission
