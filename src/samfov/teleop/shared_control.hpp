#pragma once
/// @file
/// Who commands what, from one input reading per control period. The operator drives the tool
/// (task 1) with the deadman held; the yaw (task 2) belongs to the FoV optimizer unless the
/// operator takes it (take_yaw); the autonomy button starts and stops the autonomous insertion.
/// An input that is not live (not connected: lost; no event for input_timeout_s: stale) or a
/// released deadman commands zero, so the tool reference decelerates and holds. Presses are
/// rising edges of a live input; a stale or lost input never toggles anything.
/// Real-time safe.

#include <Eigen/Core>

#include "samfov/operator_input/operator_input.hpp"
#include "samfov/teleop/teleop_config.hpp"

namespace samfov::teleop {

enum class InputStatus { kOk, kStale, kLost };
const char* toString(InputStatus status);

/// The operator's command in stick units (each component in [-1, 1]), in the operator frame.
struct OperatorCommand {
  InputStatus status = InputStatus::kLost;
  bool deadman = false;
  bool motion_enabled = false;                        // live and deadman held
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();   // (right, up, trigger)
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();  // about the frame's (x, y, z)
  bool operator_has_yaw = false;
  double yaw_stick = 0.0;  // when the operator has the yaw
  bool autonomy_pressed = false;
  bool frame_changed = false;
  JoystickFrame frame = JoystickFrame::kCamera;
};

class SharedControl {
 public:
  explicit SharedControl(const TeleopConfig& config);
  OperatorCommand update(const InputReading& reading, double t_s);
  bool operatorHasYaw() const { return operator_yaw_; }
  JoystickFrame frame() const { return frame_; }

 private:
  double timeout_s_;
  bool operator_yaw_;
  JoystickFrame frame_;
  std::array<bool, kButtonCount> previous_{};
  bool have_previous_ = false;
};

}  // namespace samfov::teleop
