// The teleop loop on a game controller that is unplugged mid-motion: SDL's own virtual pad
// drives SdlGameControllerInput (the real SDL path: events, the GameController mapping, the
// removal event), and the tool comes to rest within the braking distance of the unplug.
#include <gtest/gtest.h>

#include <SDL.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "common/sdl_virtual_pad.hpp"
#include "samfov/operator_input/sdl_input.hpp"
#include "teleop_test_util.hpp"

namespace samfov::teleop {
namespace {

/// A person with a pad: plugged in at 0.2 s, the deadman held from 0.3 s, the left stick full
/// up from 0.5 s, unplugged (still pushed) at 2.5 s. Each read moves the virtual pad first.
class PersonWithPad : public InputSource {
 public:
  InputReading read(double t) override {
    if (t >= 0.2 && !plugged_) {
      pad_ = std::make_unique<samfov::test::VirtualPad>("samfov test pad");
      plugged_ = true;
    }
    if (pad_ && t >= 0.3) pad_->button(SDL_CONTROLLER_BUTTON_RIGHTSHOULDER, true);
    if (pad_ && t >= 0.5) pad_->axis(SDL_CONTROLLER_AXIS_LEFTY, -32768);  // SDL: up is negative
    if (pad_ && t >= 2.5) pad_.reset();                                   // unplugged
    return source_.read(t);
  }
  std::string describe() const override { return source_.describe(); }

 private:
  SdlGameControllerInput source_;
  std::unique_ptr<samfov::test::VirtualPad> pad_;
  bool plugged_ = false;
};

TEST(TeleopSdl, UnpluggedPadStopsTheTool) {
  ASSERT_EQ(SDL_InitSubSystem(SDL_INIT_JOYSTICK), 0) << SDL_GetError();
  if (SDL_NumJoysticks() != 0) GTEST_SKIP() << "a real joystick is attached";
  {
    PersonWithPad person;
    TeleopRunOptions run;
    run.out_dir = (std::filesystem::temp_directory_path() / "samfov_teleop_sdl").string();
    std::filesystem::remove_all(run.out_dir);
    run.config.twist_frame = JoystickFrame::kWorld;
    run.input = &person;
    run.realtime = false;
    run.duration_s = 4.5;
    const TeleopResult r = runTeleop(test::defaultMission(), run);
    ASSERT_GE(r.stops.size(), 1u);
    const StopEvent& s = r.stops[0];
    EXPECT_EQ(s.cause, "input lost");
    EXPECT_NEAR(s.t, 2.5, 0.002);
    EXPECT_NEAR(s.speed_m_s, run.config.limits.linear_speed_m_s, 1e-3);
    const double v = run.config.limits.linear_speed_m_s;
    const double braking = v * v / (2.0 * run.config.limits.linear_accel_m_s2);
    std::printf(
        "unplugged at %.1f mm/s: reference %.2f mm, tip %.2f mm (braking %.2f mm), rest "
        "after %.2f s\n",
        s.speed_m_s * 1e3, s.reference_travel_m * 1e3, s.tip_travel_m * 1e3, braking * 1e3,
        s.rest_after_s);
    EXPECT_LE(s.reference_travel_m, braking + 0.001);
    EXPECT_LE(s.tip_travel_m, braking + 0.003);
    EXPECT_GT(s.rest_after_s, 0.0);
    // The tool moved in W's +y while the pad pushed up (world frame).
    const auto log = test::readLog(run.out_dir + "/log.csv");
    const auto& y = log.at("ee_des_y [m]");
    EXPECT_GT(y.back() - y.front(), 0.07);
  }
  SDL_QuitSubSystem(SDL_INIT_JOYSTICK);
}

}  // namespace
}  // namespace samfov::teleop
