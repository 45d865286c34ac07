#pragma once
/// @file
/// Summary metrics of a closed-loop run (summary.json), accumulated from every 1 kHz step, so
/// they do not depend on the log decimation. Deviations "from the step" are measured from the
/// true EE pose at yaw_step_at_s (what the base motion caused); "static" ones from the desired
/// (held) pose before the step (what a model error causes).

#include <array>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "samfov/mission/step_sample.hpp"

namespace samfov::mission {

struct MetricsConfig {
  double yaw_step_at_s = 1.0;
  double yaw_initial_rad = 0.0;
  double yaw_target_rad = 0.0;    // equals yaw_initial_rad when there is no step
  double settle_band_rel = 0.02;  // of the step size
  int accel_window_steps = 10;    // yaw acceleration = difference of qd0 over this many steps
  bool track_lambda = true;       // false: the controller has no Lambda (naive baseline)
};

struct RunSummary {
  long steps = 0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  double real_time_factor = 0.0;  // sim_time_s / wall_time_s

  // From the true EE pose at the first step with t >= yaw_step_at_s.
  double ee_pos_dev_max_m = 0.0;
  double ee_pos_dev_final_m = 0.0;
  double ee_rot_dev_max_deg = 0.0;
  double ee_rot_dev_final_deg = 0.0;
  // Static: true EE pose vs the desired pose, at the step (settled sag) and its maximum before.
  double ee_pos_dev_static_m = 0.0;
  double ee_pos_dev_static_max_m = 0.0;
  double ee_rot_dev_static_deg = 0.0;
  // Tracking error vs the desired pose over the whole run.
  double ee_pos_err_max_m = 0.0;
  double ee_rot_err_max_deg = 0.0;

  double yaw_step_at_s = 1.0;
  double yaw_target_deg = 0.0;  // the set-point the settle band is centred on
  double yaw_step_deg = 0.0;
  double yaw_final_deg = 0.0;
  std::optional<double> yaw_settle_time_s;  // unset: never settled in the 2 % band
  std::optional<double> yaw_rise_time_s;    // 10 % to 90 % of the step
  double yaw_overshoot_deg = 0.0;           // beyond the target, in the step's direction
  double yaw_rate_peak_deg_s = 0.0;
  double yaw_accel_peak_deg_s2 = 0.0;
  double yaw_des_rate_peak_deg_s = 0.0;  // of the shaped reference

  VectorN tau_abs_max = VectorN::Zero();
  VectorN q_min = VectorN::Constant(1e300);
  VectorN q_max = VectorN::Constant(-1e300);
  VectorN qd_abs_max = VectorN::Zero();
  long nonfinite_count = 0;
  // From the simulator (the truth), filled in by the runner: control periods in which a joint's
  // position-limit constraint pushed, and that ended with a joint over its velocity limit.
  long position_limit_active_steps = 0;
  long velocity_limit_exceeded_steps = 0;
  std::map<int, long> status_counts;
  double lambda_offdiag_max_rel = 0.0;  // written as null when !has_lambda
  bool has_lambda = true;
  /// The coupling deviation: the tool tip's transient motion caused by the base motion, with
  /// the quasi-static shift of a model error taken out. The quasi-static prediction moves from
  /// the pose at the step to the final pose in proportion to the yaw's progress,
  /// p_qs(t) = p_step + s(t) (p_final - p_step), s = (yaw - yaw_step) / (yaw_final - yaw_step)
  /// clamped to [0, 1]; ee_pos_coupling_max_m = max |p - p_qs| after the step. The *total*
  /// deviation is ee_pos_dev_max_m.
  double ee_pos_coupling_max_m = 0.0;
  /// Peak |roll|, |pitch| of the suspended platform over the run, deg; and their peak change
  /// from the step on (what the base motion caused).
  double platform_roll_max_deg = 0.0;
  double platform_pitch_max_deg = 0.0;
  double platform_tilt_change_max_deg = 0.0;
};

class RunMetrics {
 public:
  explicit RunMetrics(const MetricsConfig& config);
  /// Call once per control step, in time order.
  void add(const StepSample& sample);
  /// The metrics so far; wall_time_s is the caller's to fill in.
  RunSummary summary(double wall_time_s) const;

 private:
  MetricsConfig config_;
  RunSummary sum_;
  bool have_step_pose_ = false;
  Eigen::Vector3d p_step_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_step_ = Eigen::Quaterniond::Identity();
  bool in_band_ = false;
  std::optional<double> t_entered_band_;
  std::optional<double> t_10_, t_90_;
  std::array<double, 64> qd0_ring_{};
  std::array<double, 64> t_ring_{};
  long count_ = 0;
  double prev_yaw_des_ = 0.0, prev_t_ = 0.0;
  StepSample last_;
  // After the step: (yaw, p) every trajectory_stride_ steps, for the coupling metric.
  struct TrajectoryPoint {
    double yaw;
    Eigen::Vector3d p;
  };
  std::vector<TrajectoryPoint> trajectory_;
  long after_step_count_ = 0;
  double roll_step_ = 0.0, pitch_step_ = 0.0;
};

/// Rotation angle between two orientations, deg.
double rotationDeviationDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

/// Writes summary.json. `status_name` maps a status code to its name; `extra` is merged in as
/// top-level string fields (scenario file, mode, controller, notes). Throws samfov::Error on
/// failure.
void writeSummaryJson(const std::string& path, const RunSummary& summary,
                      const std::function<std::string(int)>& status_name,
                      const std::map<std::string, std::string>& extra);

}  // namespace samfov::mission
