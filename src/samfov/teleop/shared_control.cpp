#include "samfov/teleop/shared_control.hpp"

#include <algorithm>
#include <cmath>

namespace samfov::teleop {
namespace {

double axis(const OperatorInput& in, int a, double lo) {
  const double v = in.axes[static_cast<std::size_t>(a)];
  return std::isfinite(v) ? std::clamp(v, lo, 1.0) : 0.0;
}

}  // namespace

const char* toString(InputStatus status) {
  switch (status) {
    case InputStatus::kOk:
      return "ok";
    case InputStatus::kStale:
      return "stale";
    case InputStatus::kLost:
      return "lost";
  }
  return "?";
}

SharedControl::SharedControl(const TeleopConfig& config)
    : timeout_s_(config.input_timeout_s),
      operator_yaw_(!config.fov_drives_yaw),
      frame_(config.twist_frame) {}

OperatorCommand SharedControl::update(const InputReading& reading, double t_s) {
  OperatorCommand c;
  c.status = !reading.connected                            ? InputStatus::kLost
             : !(t_s - reading.last_event_s <= timeout_s_) ? InputStatus::kStale
                                                           : InputStatus::kOk;
  if (c.status == InputStatus::kOk) {
    const auto& b = reading.input.buttons;
    const auto pressed = [&](int i) {
      return have_previous_ && b[static_cast<std::size_t>(i)] &&
             !previous_[static_cast<std::size_t>(i)];
    };
    if (pressed(kTakeYaw)) operator_yaw_ = !operator_yaw_;
    if (pressed(kCycleFrame)) {
      frame_ = frame_ == JoystickFrame::kWorld  ? JoystickFrame::kBase
               : frame_ == JoystickFrame::kBase ? JoystickFrame::kCamera
                                                : JoystickFrame::kWorld;
      c.frame_changed = true;
    }
    c.autonomy_pressed = pressed(kAutonomy);
    // Buttons held when the input came (back) count as already pressed: no toggle on connect.
    previous_ = b;
    have_previous_ = true;
    c.deadman = b[kDeadman];
  } else {
    have_previous_ = false;
  }
  c.frame = frame_;
  c.operator_has_yaw = operator_yaw_;
  c.motion_enabled = c.status == InputStatus::kOk && c.deadman;
  if (!c.motion_enabled) return c;
  const OperatorInput& in = reading.input;
  c.linear = {axis(in, kLeftX, -1.0), axis(in, kLeftY, -1.0),
              axis(in, kTriggerRight, 0.0) - axis(in, kTriggerLeft, 0.0)};
  c.angular = {axis(in, kRightY, -1.0), 0.0, operator_yaw_ ? 0.0 : axis(in, kRightX, -1.0)};
  if (operator_yaw_) c.yaw_stick = axis(in, kRightX, -1.0);
  return c;
}

}  // namespace samfov::teleop
