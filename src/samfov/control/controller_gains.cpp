#include "samfov/control/controller_gains.hpp"

#include <cmath>
#include <string>

#include "samfov/core/error.hpp"

namespace samfov {
namespace {

constexpr const char* kWhere = "controller gains";

void nonNegative(double value, const char* field) {
  if (!(std::isfinite(value) && value >= 0.0)) {
    throw Error(kWhere, std::string(field) + ": expected a finite number >= 0, got " +
                            std::to_string(value));
  }
}

void positive(double value, const char* field) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw Error(kWhere, std::string(field) + ": expected a finite number > 0, got " +
                            std::to_string(value));
  }
}

template <typename Vector>
void nonNegative(const Vector& v, const char* field) {
  for (int i = 0; i < v.size(); ++i) {
    if (!(std::isfinite(v[i]) && v[i] >= 0.0)) {
      throw Error(kWhere, std::string(field) + "[" + std::to_string(i) +
                              "]: expected a finite number >= 0, got " + std::to_string(v[i]));
    }
  }
}

void inUnitInterval(double value, const char* field, bool include_one) {
  if (!(value > 0.0 && (include_one ? value <= 1.0 : value < 1.0))) {
    throw Error(kWhere, std::string(field) + ": expected a number in (0, 1" +
                            (include_one ? "]" : ")") + ", got " + std::to_string(value));
  }
}

}  // namespace

void validateControllerGains(const ControllerGains& g) {
  nonNegative(g.ee.K_P, "ee.K_P");
  nonNegative(g.ee.K_O, "ee.K_O");
  nonNegative(g.ee.K_D, "ee.K_D");
  nonNegative(g.yaw.K_O, "yaw.K_O");
  nonNegative(g.yaw.K_D, "yaw.K_D");
  nonNegative(g.elbow.K_D, "elbow.K_D");
  nonNegative(g.elbow.limit_margin_rad, "elbow.limit_margin_deg");
  nonNegative(g.elbow.limit_stiffness, "elbow.limit_stiffness");
  positive(g.admittance.inertia, "admittance.M");
  nonNegative(g.admittance.damping, "admittance.D");
  positive(g.observer.gain, "observer.gain");
  nonNegative(g.observer.limit_Nm, "observer.limit_Nm");
  if (g.observer.delay_periods < 0 || g.observer.delay_periods > 16) {
    throw Error(kWhere, "observer.delay_periods: expected an integer in [0, 16], got " +
                            std::to_string(g.observer.delay_periods));
  }
  nonNegative(g.platform.imu_filter_time_s, "platform.imu_filter_time_s");
  if (!g.platform.p_W_S.allFinite()) {
    throw Error(kWhere, "platform.p_W_S (suspension_point_m): expected finite numbers");
  }
  nonNegative(g.safety.safe_damping, "safety.safe_damping");
  inUnitInterval(g.safety.rank_loss_threshold, "safety.rank_loss_threshold", false);
  inUnitInterval(g.safety.damping_threshold, "safety.damping_threshold", false);
  nonNegative(g.safety.damping_max, "safety.damping_max");
  inUnitInterval(g.safety.effort_scale, "safety.effort_scale", true);
  positive(g.shaper.max_rate, "shaper.max_rate_deg_s");
  positive(g.shaper.max_accel, "shaper.max_accel_deg_s2");
  nonNegative(g.shaper.min_duration, "shaper.min_duration_s");
  nonNegative(g.shaper.joint_limit_margin_rad, "shaper.joint_limit_margin_deg");
}

}  // namespace samfov
