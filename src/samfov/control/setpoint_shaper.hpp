#pragma once
/// @file
/// Set-point shaping of the base-yaw reference: a new target starts a minimum-jerk (quintic)
/// transfer from the current reference state (position, rate, acceleration) to rest at the
/// target, with a duration long enough to respect the rate and acceleration limits. A 50 deg step
/// therefore reaches task 2 as a smooth trajectory with consistent rate and acceleration
/// feed-forward, never as an impulse. Targets are clamped to what A1 can follow (A1 turns back by
/// about the yaw angle while the tool tip is held). Allocation-free, never throws.

#include "samfov/control/controller_gains.hpp"
#include "samfov/model/robot_model.hpp"

namespace samfov {

/// Position, rate and acceleration of a shaped reference.
struct ShapedReference {
  double position = 0.0;
  double rate = 0.0;
  double accel = 0.0;
};

/// One-dimensional minimum-jerk shaper with rate and acceleration limits.
class MinimumJerkShaper {
 public:
  explicit MinimumJerkShaper(const ShaperGains& gains = ShaperGains{});
  /// Holds `position` at rest.
  void reset(double position);
  /// Plans a quintic from the current reference state to rest at `target`. Re-planning with the
  /// same target is a no-op, so calling this every cycle is fine.
  void setTarget(double target);
  /// Advances the reference by dt (s) and returns it.
  ShapedReference advance(double dt);
  ShapedReference current() const { return current_; }
  double target() const { return target_; }
  /// Planned duration of the current transfer (0 when at rest).
  double duration() const { return duration_; }
  /// True once the transfer has ended.
  bool atRest() const { return elapsed_ >= duration_; }

 private:
  ShaperGains gains_;
  ShapedReference current_;
  double target_ = 0.0;
  double coeff_[6] = {0, 0, 0, 0, 0, 0};  // p(t) = sum coeff_k t^k
  double duration_ = 0.0;
  double elapsed_ = 0.0;
};

/// Base-yaw interval [lower, upper] the arm can follow from configuration q: the base joint
/// limits, intersected with the yaws for which A1 (turning back by the yaw change, with the sign
/// given by the axes' alignment) stays `margin` inside its limits.
struct YawRange {
  double lower = 0.0;
  double upper = 0.0;
};
YawRange followableYawRange(const RobotModel& model, const VectorN& q, double margin);

/// Clamp + shaper: what the mission feeds into TaskReferences::yaw_*. Copies what it needs from
/// the model.
class YawReferenceGenerator {
 public:
  YawReferenceGenerator(const RobotModel& model, const ShaperGains& gains = ShaperGains{});
  /// Holds the current yaw q[0] at rest.
  void reset(const VectorN& q);
  /// Clamps the target to followableYawRange(q) and re-plans (only when the request changed or
  /// the clamp moved it by more than 1e-3 rad); returns the target the shaper now heads to.
  double setTarget(double yaw_target, const VectorN& q);
  ShapedReference advance(double dt) { return shaper_.advance(dt); }
  ShapedReference current() const { return shaper_.current(); }
  double target() const { return shaper_.target(); }
  const MinimumJerkShaper& shaper() const { return shaper_; }

 private:
  double base_lower_, base_upper_;  // base yaw joint limits
  double a1_lower_, a1_upper_;      // A1 limits
  double a1_per_yaw_;               // dq1/dq0 that keeps the arm still in W (-1 or +1)
  ShaperGains gains_;
  MinimumJerkShaper shaper_;
  double last_request_ = 0.0;
  static constexpr double kReplanTolerance = 1e-3;  // rad
};

}  // namespace samfov
