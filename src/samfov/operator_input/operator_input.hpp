#pragma once
/// @file
/// What an operator's input device says, whatever the device: a game controller (SDL2), a
/// scripted CSV, or the operator's web page. The teleop loop reads one source once per control
/// period and decides from `connected` and `last_event_s` whether the input is live, stale or
/// lost (teleop/teleop_config.hpp's timeout); a source never decides that itself.
///
/// The mapping (the same for every source; README "Teleoperation"):
///   left stick      translation in the chosen frame's x (right) and y (up)
///   triggers        translation along z: right trigger +z, left trigger -z
///   right stick     rotation: x about the frame's z, y about the frame's x; with the yaw
///                   taken by the operator, x drives the base yaw instead
///   deadman         held: motion allowed; released: the tool comes to a smooth stop and holds
///   take_yaw        pressed: the operator takes the base yaw from the FoV optimizer, or gives
///                   it back
///   autonomy        pressed: starts the autonomous insertion, or stops it and holds
///   cycle_frame     pressed: the twist frame goes world -> base -> camera -> world

#include <array>
#include <limits>
#include <string>

namespace samfov::teleop {

/// Sticks in [-1, 1] with +x right and +y up (pushed away from the operator); triggers in
/// [0, 1], 0 released.
enum Axis : int { kLeftX, kLeftY, kRightX, kRightY, kTriggerLeft, kTriggerRight };
constexpr int kAxisCount = 6;

/// Buttons are levels (true while held); the loop detects presses as rising edges.
enum Button : int { kDeadman, kTakeYaw, kAutonomy, kCycleFrame };
constexpr int kButtonCount = 4;

/// Column names of the scripted input CSV and keys of the web page's JSON, in enum order.
constexpr std::array<const char*, kAxisCount> kAxisNames{
    "left_x", "left_y", "right_x", "right_y", "trigger_left", "trigger_right"};
constexpr std::array<const char*, kButtonCount> kButtonNames{"deadman", "take_yaw", "autonomy",
                                                             "cycle_frame"};

struct OperatorInput {
  std::array<double, kAxisCount> axes{};
  std::array<bool, kButtonCount> buttons{};
};

/// One read of a source.
struct InputReading {
  OperatorInput input;  // all zero and released when not connected
  /// False: no device yet, the device was removed, the script ended, or no page has sent.
  bool connected = false;
  /// Loop-clock time (s) of the latest event the source received. A source that reports its
  /// state continuously (a game controller) stamps every read.
  double last_event_s = -std::numeric_limits<double>::infinity();
};

/// An input device. read() is called once per control period from the loop's thread and must
/// not block: no I/O waits, no locks held by other threads for long.
class InputSource {
 public:
  virtual ~InputSource() = default;
  /// The input at loop time t_s (s since the session started).
  virtual InputReading read(double t_s) = 0;
  /// One line for the console and summary.json ("script datasets/teleop/x.csv", "sdl: Xbox
  /// Controller", "web page").
  virtual std::string describe() const = 0;
};

}  // namespace samfov::teleop
