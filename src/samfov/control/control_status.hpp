#pragma once
/// @file
/// What a controller step did. Real-time steps never throw; they return one of these.

namespace samfov {

/// Result of one controller step, ordered from benign to severe. A step reports the most severe
/// condition it met. The "safe" statuses mean the command is the safe command: gravity
/// compensation plus joint damping (and, with a velocity-controlled base, a zero yaw-rate
/// reference with the admittance state reset).
enum class ControlStatus {
  kOk = 0,
  /// A task inverse Lambda_i was damped because J_3^aug is close to losing rank (the projector
  /// is never damped).
  kDampedNearSingular,
  /// The torque limits were reached; lower-priority task torques were scaled down (task 3 first,
  /// then 2, then 1). The strict hierarchy still holds for the unscaled tasks.
  kSaturatedScaled,
  /// Even gravity compensation alone (or the safe command) exceeded a limit: joint-by-joint
  /// clipping was applied, which breaks the decoupling.
  kSaturatedClipped,
  /// Safe command: a non-finite value in the state or the references.
  kSafeNonFiniteInput,
  /// Safe command: J_3^aug lost rank (its normalised conditioning fell below the threshold).
  kSafeRankLoss,
  /// Safe command: the computed command was non-finite (numerical breakdown).
  kSafeNonFiniteOutput,
  /// Safe command: the joint-state monitor latched a sensor fault (a frozen reading or a
  /// persistent jump, joint_state_monitor.hpp); sent by the loop through safeStop().
  kSafeSensorFault,
};

inline constexpr int kControlStatusCount = 8;

/// Stable lower-case name for logs ("ok", "damped_near_singular", ...).
inline const char* toString(ControlStatus status) {
  switch (status) {
    case ControlStatus::kOk:
      return "ok";
    case ControlStatus::kDampedNearSingular:
      return "damped_near_singular";
    case ControlStatus::kSaturatedScaled:
      return "saturated_scaled";
    case ControlStatus::kSaturatedClipped:
      return "saturated_clipped";
    case ControlStatus::kSafeNonFiniteInput:
      return "safe_nonfinite_input";
    case ControlStatus::kSafeRankLoss:
      return "safe_rank_loss";
    case ControlStatus::kSafeNonFiniteOutput:
      return "safe_nonfinite_output";
    case ControlStatus::kSafeSensorFault:
      return "safe_sensor_fault";
  }
  return "unknown";
}

/// True for the statuses whose command is the safe fallback.
inline bool isSafeFallback(ControlStatus status) {
  return status == ControlStatus::kSafeNonFiniteInput || status == ControlStatus::kSafeRankLoss ||
         status == ControlStatus::kSafeNonFiniteOutput || status == ControlStatus::kSafeSensorFault;
}

}  // namespace samfov
