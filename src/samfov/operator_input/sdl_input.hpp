#pragma once
/// @file
/// A game controller through SDL2's GameController API, which gives every known pad (Xbox,
/// PlayStation, Switch Pro, and any joystick with an SDL_GAMECONTROLLERCONFIG mapping) the same
/// standard layout, so the mapping below holds whatever the operator plugs in. SDL stays in
/// sdl_input.cpp: no header of samfov includes it.
///
/// Mapping (datasets/teleop/README.md, "Input devices"), SDL name -> samfov:
///   left stick x, y       kLeftX, kLeftY    (SDL's y is down-positive: inverted, so up is +)
///   right stick x, y      kRightX, kRightY  (the same inversion)
///   left, right trigger   kTriggerLeft, kTriggerRight in [0, 1]
///   RIGHTSHOULDER (RB/R1) kDeadman, held
///   Y (north)             kTakeYaw
///   A (south)             kAutonomy
///   BACK (select/share)   kCycleFrame
/// Each stick has a radial dead zone: a deflection of radius r <= stick_dead_zone reads 0, a
/// larger one keeps its direction and is rescaled to (r - dz) / (1 - dz), at most 1, so the
/// output starts at 0 without a step and reaches 1 at full deflection. Triggers have the same
/// dead zone along their one axis.
///
/// Hot-plug: the first game controller present is opened. When it is removed, read() says not
/// connected (the loop brings the tool to rest) until a controller is attached again, and then
/// opens that one. While a controller is attached, every read stamps last_event_s = t: the pad
/// reports its state continuously.

#include <array>
#include <memory>
#include <string>

#include "samfov/operator_input/operator_input.hpp"

namespace samfov::teleop {

struct SdlInputOptions {
  /// Radial dead zone of each stick, in [0, 1): a worn stick's rest offset reads as zero.
  double stick_dead_zone = 0.08;
  /// Dead zone of each trigger, in [0, 1).
  double trigger_dead_zone = 0.08;
};

/// One per process: SDL's event queue is global, and two readers would take each other's
/// hot-plug events (the constructor throws if another one exists). Construct it and call read()
/// from the same thread.
class SdlGameControllerInput : public InputSource {
 public:
  /// Initialises SDL's game-controller subsystem (no video; background events allowed, no
  /// signal handlers, so Ctrl-C stays the program's) and opens the first controller present.
  /// Throws samfov::Error with SDL_GetError() if SDL cannot initialise, or for options out of
  /// range.
  explicit SdlGameControllerInput(SdlInputOptions options = {});
  ~SdlGameControllerInput() override;
  SdlGameControllerInput(const SdlGameControllerInput&) = delete;
  SdlGameControllerInput& operator=(const SdlGameControllerInput&) = delete;

  /// Pumps SDL's events (non-blocking), then reads the open controller.
  InputReading read(double t_s) override;
  /// "sdl: <controller name>", or "sdl: no game controller" while none is open.
  std::string describe() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The stick mapping above, exposed for tests: SDL's raw axis values (-32768..32767, y down)
/// to samfov's (x right, y up), with the radial dead zone.
std::array<double, 2> mapStick(int raw_x, int raw_y, double dead_zone);
/// A trigger's raw value (0..32767) to [0, 1] with its dead zone.
double mapTrigger(int raw, double dead_zone);

}  // namespace samfov::teleop
