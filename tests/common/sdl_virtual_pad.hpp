#pragma once
// SDL's virtual game controller (SDL >= 2.26) for tests: a pad in SDL's standard layout that a
// test moves and unplugs as a person would a real one.
#include <gtest/gtest.h>

#include <SDL.h>

namespace samfov::test {

// A virtual pad in SDL's standard layout: button i is SDL_GameControllerButton i, axis i is
// SDL_GameControllerAxis i.
class VirtualPad {
 public:
  explicit VirtualPad(const char* name) {
    SDL_VirtualJoystickDesc desc;
    SDL_zero(desc);
    desc.version = SDL_VIRTUAL_JOYSTICK_DESC_VERSION;
    desc.type = SDL_JOYSTICK_TYPE_GAMECONTROLLER;
    desc.naxes = SDL_CONTROLLER_AXIS_MAX;
    desc.nbuttons = SDL_CONTROLLER_BUTTON_MAX;
    desc.name = name;
    index_ = SDL_JoystickAttachVirtualEx(&desc);
    EXPECT_GE(index_, 0) << SDL_GetError();
    joystick_ = SDL_JoystickOpen(index_);
    EXPECT_NE(joystick_, nullptr) << SDL_GetError();
    EXPECT_EQ(SDL_IsGameController(index_), SDL_TRUE);
    axis(SDL_CONTROLLER_AXIS_TRIGGERLEFT, -32768);  // a trigger at rest: the raw axis' minimum
    axis(SDL_CONTROLLER_AXIS_TRIGGERRIGHT, -32768);
  }
  ~VirtualPad() { detach(); }
  void axis(SDL_GameControllerAxis a, int value) {
    ASSERT_EQ(SDL_JoystickSetVirtualAxis(joystick_, a, static_cast<Sint16>(value)), 0);
  }
  void button(SDL_GameControllerButton b, bool down) {
    ASSERT_EQ(SDL_JoystickSetVirtualButton(joystick_, b, down ? 1 : 0), 0);
  }
  void detach() {
    if (joystick_ == nullptr) return;
    const SDL_JoystickID id = SDL_JoystickInstanceID(joystick_);
    SDL_JoystickClose(joystick_);
    joystick_ = nullptr;
    // The device index may have moved; find ours by its instance id.
    for (int i = 0; i < SDL_NumJoysticks(); ++i) {
      if (SDL_JoystickGetDeviceInstanceID(i) == id) {
        EXPECT_EQ(SDL_JoystickDetachVirtual(i), 0) << SDL_GetError();
        return;
      }
    }
    ADD_FAILURE() << "virtual pad not found to detach";
  }

 private:
  int index_ = -1;
  SDL_Joystick* joystick_ = nullptr;
};

}  // namespace samfov::test
