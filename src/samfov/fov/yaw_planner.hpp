#pragma once
/// @file
/// The hand-off from the FoV optimizer to the controller's secondary task: re-plans at a fixed
/// rate (10 Hz by default) from the latest configuration and target estimates, with the yaw
/// target in force as the hysteresis incumbent, and feeds psi* through control's
/// YawReferenceGenerator (clamp to what A1 can follow, minimum-jerk shaping), whose shaped
/// reference goes into TaskReferences::yaw_*. A slowly moving target therefore moves the yaw
/// target only when the view gain beats the hysteresis margin: no dither.

#include <optional>

#include "samfov/control/setpoint_shaper.hpp"
#include "samfov/fov/fov_optimizer.hpp"

namespace samfov::fov {

class FovYawPlanner {
 public:
  FovYawPlanner(const RobotModel& model, const CameraModel& camera, const FovConfig& config,
                const ShaperGains& shaper = ShaperGains{}, double rate_hz = 10.0);

  /// Holds the yaw q[0]; the next update() re-plans at once.
  void reset(const VectorN& q);
  /// Re-plans if a period has passed since the last plan (t in s). Returns true if it did.
  bool update(double t, const VectorN& q, const ViewTargets& targets);
  /// Advances the shaped yaw reference by dt (s).
  ShapedReference advance(double dt) { return generator_.advance(dt); }
  ShapedReference reference() const { return generator_.current(); }
  /// The yaw target the shaper heads to (after the clamp).
  double target() const { return generator_.target(); }
  /// How often the yaw target changed since reset().
  int targetChanges() const { return target_changes_; }
  int plans() const { return plans_; }
  /// The last plan's result (empty before the first).
  const std::optional<FovResult>& lastResult() const { return last_; }
  FovOptimizer& optimizer() { return optimizer_; }
  /// The shaped yaw reference the plans feed (a mission may also steer it, e.g. to sweep).
  YawReferenceGenerator& generator() { return generator_; }

 private:
  FovOptimizer optimizer_;
  YawReferenceGenerator generator_;
  double period_s_;
  double next_plan_t_ = 0.0;
  bool planned_ = false;
  int target_changes_ = 0;
  int plans_ = 0;
  std::optional<FovResult> last_;
};

}  // namespace samfov::fov
