// SdlGameControllerInput against SDL's own virtual game controller (SDL >= 2.26): hot-plug,
// the axis signs, the dead zone and the button mapping, as a real pad would drive them.
#include <gtest/gtest.h>

#include <SDL.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

#include "common/sdl_virtual_pad.hpp"
#include "samfov/core/error.hpp"
#include "samfov/operator_input/sdl_input.hpp"

namespace samfov::teleop {
namespace {

using test::VirtualPad;

constexpr int kMin = -32768;
constexpr int kMax = 32767;

TEST(SdlMapping, RadialDeadZoneIsContinuousAndKeepsTheDirection) {
  const double dz = 0.08;
  for (int deg = 0; deg < 360; deg += 7) {
    const double a = deg * M_PI / 180.0;
    for (double r : {0.0, 0.05, 0.0799, 0.0801, 0.1, 0.5, 0.9, 1.0, 1.3}) {
      const int raw_x =
          static_cast<int>(std::lround(std::clamp(r * std::cos(a), -1.0, 1.0) * kMax));
      const int raw_y = static_cast<int>(
          std::lround(std::clamp(-r * std::sin(a), -1.0, 1.0) * kMax));  // SDL: y down
      const std::array<double, 2> v = mapStick(raw_x, raw_y, dz);
      const double r_in = std::hypot(raw_x / double(kMax), raw_y / double(kMax));
      const double r_out = std::hypot(v[0], v[1]);
      if (r_in <= dz) {
        EXPECT_EQ(r_out, 0.0) << deg << " " << r;
        continue;
      }
      EXPECT_NEAR(r_out, (std::min(r_in, 1.0) - dz) / (1 - dz), 1e-12) << deg << " " << r;
      EXPECT_LE(r_out, 1.0 + 1e-12);
      // Same direction, with y up.
      EXPECT_NEAR(std::atan2(v[1], v[0]), std::atan2(-raw_y, raw_x), 1e-9) << deg << " " << r;
    }
  }
  // Just outside the dead zone the output is small: no step.
  const int edge = static_cast<int>(std::ceil(0.0801 * kMax));
  EXPECT_LT(mapStick(edge, 0, dz)[0], 1e-3);
  EXPECT_GT(mapStick(edge, 0, dz)[0], 0.0);
  EXPECT_EQ(mapStick(kMax, 0, dz)[0], 1.0);
  EXPECT_EQ(mapStick(0, kMin, dz)[1], 1.0);  // full up, SDL's -32768, clamped
  EXPECT_EQ(mapStick(0, kMax, dz)[1], -1.0);

  EXPECT_EQ(mapTrigger(0, 0.08), 0.0);
  EXPECT_EQ(mapTrigger(static_cast<int>(0.08 * kMax), 0.08), 0.0);
  EXPECT_EQ(mapTrigger(kMax, 0.08), 1.0);
  EXPECT_NEAR(mapTrigger(kMax / 2, 0.08), (0.5 - 0.08) / 0.92, 1e-4);
  EXPECT_EQ(mapTrigger(kMin, 0.0), 0.0);
}

// SDL's joystick subsystem for the test's own calls (reference-counted with the source's).
class SdlVirtualPad : public testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(SDL_InitSubSystem(SDL_INIT_JOYSTICK), 0) << SDL_GetError();
    if (SDL_NumJoysticks() != 0) GTEST_SKIP() << "a real joystick is attached";
  }
  void TearDown() override { SDL_QuitSubSystem(SDL_INIT_JOYSTICK); }
};

TEST_F(SdlVirtualPad, HotPlugConnectsDisconnectsAndReconnects) {
  SdlGameControllerInput input;
  InputReading r = input.read(0.0);
  EXPECT_FALSE(r.connected);
  EXPECT_EQ(r.last_event_s, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(input.describe(), "sdl: no game controller");
  {
    VirtualPad pad("samfov pad one");
    pad.button(SDL_CONTROLLER_BUTTON_RIGHTSHOULDER, true);
    r = input.read(0.5);
    EXPECT_TRUE(r.connected);
    EXPECT_EQ(r.last_event_s, 0.5);
    EXPECT_TRUE(r.input.buttons[kDeadman]);
    EXPECT_EQ(input.describe(), "sdl: samfov pad one");
    r = input.read(0.6);
    EXPECT_EQ(r.last_event_s, 0.6);  // a pad reports continuously: every read is an event
    pad.detach();
    r = input.read(0.7);
    EXPECT_FALSE(r.connected);
    EXPECT_EQ(r.last_event_s, 0.6);  // the last read while attached
    EXPECT_FALSE(r.input.buttons[kDeadman]);
    EXPECT_EQ(input.describe(), "sdl: no game controller");
    EXPECT_FALSE(input.read(0.8).connected);
  }
  VirtualPad again("samfov pad two");
  r = input.read(1.0);
  EXPECT_TRUE(r.connected);
  EXPECT_EQ(r.last_event_s, 1.0);
  EXPECT_FALSE(r.input.buttons[kDeadman]);  // a new pad, nothing held
  EXPECT_EQ(input.describe(), "sdl: samfov pad two");
}

TEST_F(SdlVirtualPad, OpensAPadAlreadyPresent) {
  VirtualPad pad("samfov early pad");
  SdlGameControllerInput input;
  EXPECT_EQ(input.describe(), "sdl: samfov early pad");
  EXPECT_TRUE(input.read(0.0).connected);
  EXPECT_TRUE(input.read(0.1).connected);  // its queued "added" event opens nothing twice
}

TEST_F(SdlVirtualPad, AxesHaveUpAndRightPositiveWithTheDeadZone) {
  SdlGameControllerInput input;  // default dead zones 0.08
  VirtualPad pad("samfov axes pad");
  const auto read = [&] { return input.read(0.0).input.axes; };
  ASSERT_TRUE(input.read(0.0).connected);
  for (double v : read()) EXPECT_EQ(v, 0.0);

  pad.axis(SDL_CONTROLLER_AXIS_LEFTY, kMin);  // SDL: pushed away = up = negative
  auto axes = read();
  EXPECT_EQ(axes[kLeftY], 1.0);
  EXPECT_EQ(axes[kLeftX], 0.0);
  EXPECT_EQ(axes[kRightY], 0.0);
  pad.axis(SDL_CONTROLLER_AXIS_LEFTY, 0);
  pad.axis(SDL_CONTROLLER_AXIS_LEFTX, kMax);  // right
  axes = read();
  EXPECT_EQ(axes[kLeftX], 1.0);
  EXPECT_EQ(axes[kLeftY], 0.0);
  pad.axis(SDL_CONTROLLER_AXIS_LEFTX, 0);

  pad.axis(SDL_CONTROLLER_AXIS_RIGHTY, kMax);  // pulled towards the operator = down
  pad.axis(SDL_CONTROLLER_AXIS_RIGHTX, kMin);  // left
  axes = read();
  EXPECT_NEAR(axes[kRightY], -std::sqrt(0.5), 1e-4);  // the corner is clamped to radius 1
  EXPECT_NEAR(axes[kRightX], -std::sqrt(0.5), 1e-4);
  EXPECT_EQ(axes[kLeftX], 0.0);
  EXPECT_EQ(axes[kLeftY], 0.0);

  // A small rest offset reads zero; half way reads the rescaled value.
  pad.axis(SDL_CONTROLLER_AXIS_RIGHTX, static_cast<int>(0.05 * kMax));
  pad.axis(SDL_CONTROLLER_AXIS_RIGHTY, static_cast<int>(-0.05 * kMax));
  axes = read();
  EXPECT_EQ(axes[kRightX], 0.0);
  EXPECT_EQ(axes[kRightY], 0.0);
  pad.axis(SDL_CONTROLLER_AXIS_RIGHTY, 0);
  pad.axis(SDL_CONTROLLER_AXIS_RIGHTX, kMax / 2);
  EXPECT_NEAR(read()[kRightX], (0.5 - 0.08) / 0.92, 1e-4);

  EXPECT_EQ(read()[kTriggerLeft], 0.0);  // at rest
  pad.axis(SDL_CONTROLLER_AXIS_TRIGGERRIGHT, kMax);
  pad.axis(SDL_CONTROLLER_AXIS_TRIGGERLEFT, 0);  // SDL: half pulled
  axes = read();
  EXPECT_EQ(axes[kTriggerRight], 1.0);
  EXPECT_NEAR(axes[kTriggerLeft], (0.5 - 0.08) / 0.92, 1e-3);
}

TEST_F(SdlVirtualPad, ButtonsMapToTheDocumentedRoles) {
  SdlGameControllerInput input;
  VirtualPad pad("samfov button pad");
  ASSERT_TRUE(input.read(0.0).connected);
  const std::array<std::pair<SDL_GameControllerButton, int>, 4> mapped{
      {{SDL_CONTROLLER_BUTTON_RIGHTSHOULDER, kDeadman},
       {SDL_CONTROLLER_BUTTON_Y, kTakeYaw},
       {SDL_CONTROLLER_BUTTON_A, kAutonomy},
       {SDL_CONTROLLER_BUTTON_BACK, kCycleFrame}}};
  for (int b = 0; b < SDL_CONTROLLER_BUTTON_MAX; ++b) {
    const auto sdl = static_cast<SDL_GameControllerButton>(b);
    pad.button(sdl, true);
    const InputReading r = input.read(0.0);
    int expected = -1;
    for (const auto& [button, role] : mapped) {
      if (button == sdl) expected = role;
    }
    for (int role = 0; role < kButtonCount; ++role) {
      EXPECT_EQ(r.input.buttons[role], role == expected)
          << SDL_GameControllerGetStringForButton(sdl) << " -> " << role;
    }
    for (double v : r.input.axes) EXPECT_EQ(v, 0.0);
    pad.button(sdl, false);
  }
  for (bool held : input.read(0.0).input.buttons) EXPECT_FALSE(held);
}

TEST_F(SdlVirtualPad, OneSourcePerProcessAndDeadZonesChecked) {
  EXPECT_THROW(SdlGameControllerInput({1.0, 0.0}), Error);
  EXPECT_THROW(SdlGameControllerInput({0.1, -0.1}), Error);
  SdlGameControllerInput first;
  EXPECT_THROW(SdlGameControllerInput(), Error);
  EXPECT_EQ(first.describe(), "sdl: no game controller");
}

TEST_F(SdlVirtualPad, ASecondSourceAfterTheFirstIsGone) {
  { SdlGameControllerInput first; }
  SdlGameControllerInput second;  // SDL re-initialises
  VirtualPad pad("samfov late pad");
  EXPECT_TRUE(second.read(0.0).connected);
}

}  // namespace
}  // namespace samfov::teleop
