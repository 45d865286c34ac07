// SharedControl: the deadman gates motion, a stale or lost input commands nothing and toggles
// nothing, presses are rising edges, and buttons held when the input connects do not toggle.
#include <gtest/gtest.h>

#include "samfov/teleop/shared_control.hpp"

namespace samfov::teleop {
namespace {

InputReading live(double t, bool deadman, double left_y = 0.0) {
  InputReading r;
  r.connected = true;
  r.last_event_s = t;
  r.input.buttons[kDeadman] = deadman;
  r.input.axes[kLeftY] = left_y;
  return r;
}

TEST(SharedControl, DeadmanGatesMotion) {
  SharedControl sc{TeleopConfig{}};
  OperatorCommand c = sc.update(live(0.0, false, 1.0), 0.0);
  EXPECT_EQ(c.status, InputStatus::kOk);
  EXPECT_FALSE(c.motion_enabled);
  EXPECT_EQ(c.linear.norm(), 0.0);
  c = sc.update(live(0.001, true, 1.0), 0.001);
  EXPECT_TRUE(c.motion_enabled);
  EXPECT_EQ(c.linear, Eigen::Vector3d(0, 1, 0));
}

TEST(SharedControl, StaleAfterTheTimeoutAndLostWhenDisconnected) {
  TeleopConfig config;
  config.input_timeout_s = 0.25;
  SharedControl sc(config);
  InputReading r = live(1.0, true, 1.0);
  EXPECT_TRUE(sc.update(r, 1.2).motion_enabled);
  OperatorCommand c = sc.update(r, 1.26);
  EXPECT_EQ(c.status, InputStatus::kStale);
  EXPECT_FALSE(c.motion_enabled);
  EXPECT_EQ(c.linear.norm(), 0.0);
  r.connected = false;
  EXPECT_EQ(sc.update(r, 1.0).status, InputStatus::kLost);
  // A NaN event time is never live.
  r = live(std::nan(""), true, 1.0);
  EXPECT_EQ(sc.update(r, 1.0).status, InputStatus::kStale);
}

TEST(SharedControl, PressesAreRisingEdgesOfALiveInput) {
  TeleopConfig config;
  SharedControl sc(config);
  ASSERT_FALSE(sc.operatorHasYaw());
  // Held when the input connects: not a press.
  InputReading r = live(0.0, false);
  r.input.buttons[kTakeYaw] = true;
  sc.update(r, 0.0);
  EXPECT_FALSE(sc.operatorHasYaw());
  // Released, pressed: toggles once, holding does not toggle again.
  r = live(0.1, false);
  sc.update(r, 0.1);
  r.input.buttons[kTakeYaw] = true;
  for (int i = 0; i < 5; ++i) sc.update(r, 0.1);
  EXPECT_TRUE(sc.operatorHasYaw());
  // A press while stale is ignored, and the edge after it too (the input came back held).
  r = live(0.2, false);
  sc.update(r, 0.2);
  r.input.buttons[kTakeYaw] = true;
  sc.update(r, 0.9);  // stale: event at 0.2
  r.last_event_s = 1.0;
  sc.update(r, 1.0);
  EXPECT_TRUE(sc.operatorHasYaw());
  // The autonomy button reports a press exactly once.
  r = live(2.0, true);
  sc.update(r, 2.0);
  r.input.buttons[kAutonomy] = true;
  EXPECT_TRUE(sc.update(r, 2.001).autonomy_pressed);
  EXPECT_FALSE(sc.update(r, 2.002).autonomy_pressed);
}

TEST(SharedControl, OperatorYawTakesTheRightStickX) {
  TeleopConfig config;
  config.fov_drives_yaw = false;
  SharedControl sc(config);
  InputReading r = live(0.0, true);
  r.input.axes[kRightX] = 0.5;
  OperatorCommand c = sc.update(r, 0.0);
  EXPECT_TRUE(c.operator_has_yaw);
  EXPECT_DOUBLE_EQ(c.yaw_stick, 0.5);
  EXPECT_EQ(c.angular.z(), 0.0);
  // Without the deadman the yaw stick is ignored too.
  r.input.buttons[kDeadman] = false;
  EXPECT_EQ(sc.update(r, 0.0).yaw_stick, 0.0);
}

TEST(SharedControl, CycleFrameGoesWorldBaseCamera) {
  TeleopConfig config;
  config.twist_frame = JoystickFrame::kWorld;
  SharedControl sc(config);
  InputReading r = live(0.0, false);
  sc.update(r, 0.0);
  const JoystickFrame expected[] = {JoystickFrame::kBase, JoystickFrame::kCamera,
                                    JoystickFrame::kWorld};
  for (JoystickFrame f : expected) {
    r.input.buttons[kCycleFrame] = true;
    EXPECT_TRUE(sc.update(r, 0.0).frame_changed);
    EXPECT_EQ(sc.frame(), f);
    r.input.buttons[kCycleFrame] = false;
    sc.update(r, 0.0);
  }
}

TEST(SharedControl, OutOfRangeAndNonFiniteAxesAreClamped) {
  SharedControl sc{TeleopConfig{}};
  InputReading r = live(0.0, true);
  r.input.axes[kLeftX] = 7.0;
  r.input.axes[kLeftY] = std::nan("");
  r.input.axes[kTriggerLeft] = -1.0;  // a trigger is in [0, 1]
  const OperatorCommand c = sc.update(r, 0.0);
  EXPECT_EQ(c.linear, Eigen::Vector3d(1.0, 0.0, 0.0));
}

}  // namespace
}  // namespace samfov::teleop
