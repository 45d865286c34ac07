#include "samfov/operator_input/sdl_input.hpp"

#include <SDL.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>

#include "samfov/core/error.hpp"

namespace samfov::teleop {
namespace {

constexpr double kAxisMax = 32767.0;

// Only one instance may pump SDL's global event queue (header).
std::atomic<bool> g_instance_alive{false};

double unitAxis(int raw) { return std::clamp(raw / kAxisMax, -1.0, 1.0); }

}  // namespace

std::array<double, 2> mapStick(int raw_x, int raw_y, double dead_zone) {
  const double x = unitAxis(raw_x);
  const double y = -unitAxis(raw_y);  // SDL: down is +
  const double r = std::hypot(x, y);
  if (r <= dead_zone) return {0.0, 0.0};
  const double scale = (std::min(r, 1.0) - dead_zone) / (1.0 - dead_zone) / r;
  return {x * scale, y * scale};
}

double mapTrigger(int raw, double dead_zone) {
  const double v = std::clamp(raw / kAxisMax, 0.0, 1.0);
  return v <= dead_zone ? 0.0 : (v - dead_zone) / (1.0 - dead_zone);
}

struct SdlGameControllerInput::Impl {
  SdlInputOptions options;
  SDL_GameController* controller = nullptr;
  SDL_JoystickID instance = -1;
  std::string name;
  double last_event_s = -std::numeric_limits<double>::infinity();

  void open(int device_index) {
    if (controller != nullptr || !SDL_IsGameController(device_index)) return;
    controller = SDL_GameControllerOpen(device_index);
    if (controller == nullptr) return;  // gone again before we got to it
    instance = SDL_JoystickInstanceID(SDL_GameControllerGetJoystick(controller));
    const char* n = SDL_GameControllerName(controller);
    name = n != nullptr ? n : "unnamed game controller";
  }

  void close() {
    if (controller != nullptr) SDL_GameControllerClose(controller);
    controller = nullptr;
    instance = -1;
    name.clear();
  }

  void pump() {
    SDL_Event event;
    while (SDL_PollEvent(&event) != 0) {
      if (event.type == SDL_CONTROLLERDEVICEADDED) {
        open(event.cdevice.which);  // a device index
      } else if (event.type == SDL_CONTROLLERDEVICEREMOVED && event.cdevice.which == instance) {
        close();  // stays closed until a controller is attached again
      }
    }
    if (controller != nullptr && SDL_GameControllerGetAttached(controller) == SDL_FALSE) close();
  }
};

SdlGameControllerInput::SdlGameControllerInput(SdlInputOptions options)
    : impl_(std::make_unique<Impl>()) {
  const auto in_range = [](double dz) { return std::isfinite(dz) && dz >= 0.0 && dz < 1.0; };
  if (!in_range(options.stick_dead_zone) || !in_range(options.trigger_dead_zone)) {
    throw Error("sdl input", "dead zones: expected values in [0, 1)");
  }
  if (g_instance_alive.exchange(true)) {
    throw Error("sdl input",
                "a game-controller input exists already: expected one per process (SDL's event "
                "queue is global)");
  }
  impl_->options = options;
  SDL_SetHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
  SDL_SetHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");
  if (SDL_InitSubSystem(SDL_INIT_GAMECONTROLLER) != 0) {
    g_instance_alive = false;
    throw Error("sdl input",
                std::string("cannot initialise SDL's game controllers: ") + SDL_GetError());
  }
  for (int i = 0; i < SDL_NumJoysticks() && impl_->controller == nullptr; ++i) impl_->open(i);
}

SdlGameControllerInput::~SdlGameControllerInput() {
  impl_->close();
  SDL_QuitSubSystem(SDL_INIT_GAMECONTROLLER);
  g_instance_alive = false;
}

InputReading SdlGameControllerInput::read(double t_s) {
  Impl& m = *impl_;
  m.pump();
  InputReading reading;
  if (m.controller == nullptr) {
    reading.last_event_s = m.last_event_s;
    return reading;
  }
  const auto axis = [&](SDL_GameControllerAxis a) {
    return SDL_GameControllerGetAxis(m.controller, a);
  };
  const auto button = [&](SDL_GameControllerButton b) {
    return SDL_GameControllerGetButton(m.controller, b) != 0;
  };
  const double dz = m.options.stick_dead_zone;
  const auto left = mapStick(axis(SDL_CONTROLLER_AXIS_LEFTX), axis(SDL_CONTROLLER_AXIS_LEFTY), dz);
  const auto right =
      mapStick(axis(SDL_CONTROLLER_AXIS_RIGHTX), axis(SDL_CONTROLLER_AXIS_RIGHTY), dz);
  OperatorInput& in = reading.input;
  in.axes[kLeftX] = left[0];
  in.axes[kLeftY] = left[1];
  in.axes[kRightX] = right[0];
  in.axes[kRightY] = right[1];
  const double tdz = m.options.trigger_dead_zone;
  in.axes[kTriggerLeft] = mapTrigger(axis(SDL_CONTROLLER_AXIS_TRIGGERLEFT), tdz);
  in.axes[kTriggerRight] = mapTrigger(axis(SDL_CONTROLLER_AXIS_TRIGGERRIGHT), tdz);
  in.buttons[kDeadman] = button(SDL_CONTROLLER_BUTTON_RIGHTSHOULDER);
  in.buttons[kTakeYaw] = button(SDL_CONTROLLER_BUTTON_Y);
  in.buttons[kAutonomy] = button(SDL_CONTROLLER_BUTTON_A);
  in.buttons[kCycleFrame] = button(SDL_CONTROLLER_BUTTON_BACK);
  reading.connected = true;
  m.last_event_s = t_s;
  reading.last_event_s = t_s;
  return reading;
}

std::string SdlGameControllerInput::describe() const {
  return impl_->controller != nullptr ? "sdl: " + impl_->name : "sdl: no game controller";
}

}  // namespace samfov::teleop
