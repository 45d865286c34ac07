#include "samfov/control/setpoint_shaper.hpp"

#include <algorithm>
#include <cmath>

#include "samfov/model/kinematics.hpp"
#include "samfov/model/robot_data.hpp"

namespace samfov {
namespace {

// Peak |rate| and |accel| of p(t) = sum c_k t^k on [0, T], sampled (plus the end points).
void quinticPeaks(const double (&c)[6], double T, double* peak_rate, double* peak_accel) {
  constexpr int kSamples = 64;
  *peak_rate = 0.0;
  *peak_accel = 0.0;
  for (int i = 0; i <= kSamples; ++i) {
    const double t = T * i / kSamples;
    const double rate = c[1] + t * (2 * c[2] + t * (3 * c[3] + t * (4 * c[4] + t * 5 * c[5])));
    const double accel = 2 * c[2] + t * (6 * c[3] + t * (12 * c[4] + t * 20 * c[5]));
    *peak_rate = std::max(*peak_rate, std::abs(rate));
    *peak_accel = std::max(*peak_accel, std::abs(accel));
  }
}

// Quintic from (p0, v0, a0) at t = 0 to (pf, 0, 0) at t = T.
void quinticCoefficients(double p0, double v0, double a0, double pf, double T, double (&c)[6]) {
  const double h = pf - p0;
  const double T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
  c[0] = p0;
  c[1] = v0;
  c[2] = 0.5 * a0;
  c[3] = (20.0 * h - 12.0 * v0 * T - 3.0 * a0 * T2) / (2.0 * T3);
  c[4] = (-30.0 * h + 16.0 * v0 * T + 3.0 * a0 * T2) / (2.0 * T4);
  c[5] = (12.0 * h - 6.0 * v0 * T - a0 * T2) / (2.0 * T5);
}

}  // namespace

MinimumJerkShaper::MinimumJerkShaper(const ShaperGains& gains) : gains_(gains) {}

void MinimumJerkShaper::reset(double position) {
  current_ = ShapedReference{position, 0.0, 0.0};
  target_ = position;
  duration_ = 0.0;
  elapsed_ = 0.0;
  for (double& c : coeff_) c = 0.0;
  coeff_[0] = position;
}

void MinimumJerkShaper::setTarget(double target) {
  if (!std::isfinite(target) || target == target_) return;
  target_ = target;
  const double p0 = current_.position, v0 = current_.rate, a0 = current_.accel;
  const double h = std::abs(target - p0);
  const double v_max = std::max(gains_.max_rate, 1e-9);
  const double a_max = std::max(gains_.max_accel, 1e-9);
  // Rest-to-rest minimum jerk peaks: rate 1.875 h / T, acceleration 5.7735 h / T^2.
  double T =
      std::max({gains_.min_duration, 1.875 * h / v_max, std::sqrt(5.7735 * h / a_max), 1e-3});
  for (int iteration = 0; iteration < 60; ++iteration) {
    quinticCoefficients(p0, v0, a0, target, T, coeff_);
    double peak_rate = 0.0, peak_accel = 0.0;
    quinticPeaks(coeff_, T, &peak_rate, &peak_accel);
    // A transfer that starts above a limit can only stay at it; accept the initial values then.
    if (peak_rate <= std::max(v_max, std::abs(v0)) * 1.0001 &&
        peak_accel <= std::max(a_max, std::abs(a0)) * 1.0001) {
      break;
    }
    T *= 1.1;
  }
  duration_ = T;
  elapsed_ = 0.0;
}

ShapedReference MinimumJerkShaper::advance(double dt) {
  elapsed_ += dt;
  if (elapsed_ >= duration_) {
    elapsed_ = duration_;
    current_ = ShapedReference{target_, 0.0, 0.0};
    return current_;
  }
  const double t = elapsed_;
  const double(&c)[6] = coeff_;
  current_.position = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
  current_.rate = c[1] + t * (2 * c[2] + t * (3 * c[3] + t * (4 * c[4] + t * 5 * c[5])));
  current_.accel = 2 * c[2] + t * (6 * c[3] + t * (12 * c[4] + t * 20 * c[5]));
  return current_;
}

namespace {

// dq1/dq0 that keeps the arm still in W: -(a0 . a1) for the (collinear) yaw and A1 axes.
double a1PerYaw(const RobotModel& model) {
  RobotData data;
  forwardKinematics(model, data, VectorN::Zero());
  const double alignment = data.S[0].head<3>().dot(data.S[1].head<3>());
  return alignment < 0.0 ? 1.0 : -1.0;
}

YawRange rangeFrom(double q0, double q1, double a1_per_yaw, double base_lower, double base_upper,
                   double a1_lower, double a1_upper, double margin) {
  // Allowed change of A1; a side already inside the margin may not move further out.
  const double dq1_low = std::min(a1_lower + margin - q1, 0.0);
  const double dq1_high = std::max(a1_upper - margin - q1, 0.0);
  double d_low = dq1_low / a1_per_yaw;
  double d_high = dq1_high / a1_per_yaw;
  if (d_low > d_high) std::swap(d_low, d_high);
  YawRange range;
  range.lower = std::max(q0 + d_low, std::min(base_lower + margin, q0));
  range.upper = std::min(q0 + d_high, std::max(base_upper - margin, q0));
  return range;
}

}  // namespace

YawRange followableYawRange(const RobotModel& model, const VectorN& q, double margin) {
  const JointLimits& base = model.bodies[0].limits;
  const JointLimits& a1 = model.bodies[1].limits;
  return rangeFrom(q[0], q[1], a1PerYaw(model), base.lower, base.upper, a1.lower, a1.upper, margin);
}

YawReferenceGenerator::YawReferenceGenerator(const RobotModel& model, const ShaperGains& gains)
    : base_lower_(model.bodies[0].limits.lower),
      base_upper_(model.bodies[0].limits.upper),
      a1_lower_(model.bodies[1].limits.lower),
      a1_upper_(model.bodies[1].limits.upper),
      a1_per_yaw_(a1PerYaw(model)),
      gains_(gains),
      shaper_(gains) {}

void YawReferenceGenerator::reset(const VectorN& q) {
  shaper_.reset(q[0]);
  last_request_ = q[0];
}

double YawReferenceGenerator::setTarget(double yaw_target, const VectorN& q) {
  if (!std::isfinite(yaw_target) || !q.allFinite()) return shaper_.target();
  const YawRange range = rangeFrom(q[0], q[1], a1_per_yaw_, base_lower_, base_upper_, a1_lower_,
                                   a1_upper_, gains_.joint_limit_margin_rad);
  const double clamped = std::clamp(yaw_target, range.lower, range.upper);
  // Re-plan on a new request, or when the clamp moved the target noticeably (a clamped target
  // follows q, which carries noise; re-planning every cycle would stall the transfer).
  if (yaw_target != last_request_ || std::abs(clamped - shaper_.target()) > kReplanTolerance) {
    shaper_.setTarget(clamped);
  }
  last_request_ = yaw_target;
  return shaper_.target();
}

}  // namespace samfov
