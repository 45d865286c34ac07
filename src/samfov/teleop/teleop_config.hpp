#pragma once
/// @file
/// The teleoperation console's settings (models/teleop/default.yaml documents each key): how
/// fast and where the operator may move the tool, when an input counts as stale, how the
/// operator's yaw and the virtual fixture behave. Limits are enforced by the loop, not trusted
/// to the device.

#include <string>

#include <Eigen/Core>

#include "samfov/fov/fov_config.hpp"

namespace samfov::teleop {

/// world, base or camera (operator_frame.hpp); shared with the FoV optimizer's joystick terms.
using fov::JoystickFrame;

struct TeleopLimits {
  double linear_speed_m_s = 0.05;     // full stick
  double angular_speed_rad_s = 0.25;  // full stick
  double linear_accel_m_s2 = 0.25;    // also the smooth stop's deceleration
  double angular_accel_rad_s2 = 1.0;
  double yaw_rate_rad_s = 0.2;  // the operator's yaw, full stick
  double yaw_accel_rad_s2 = 0.5;
  /// The reference stays this close to the believed tip (the push in contact: K times this).
  double max_lead_m = 0.015;
  /// The tool tip stays inside this box in W (m).
  Eigen::Vector3d workspace_min{-0.2, -0.8, 0.15};
  Eigen::Vector3d workspace_max{1.2, 0.8, 1.6};
};

/// Pulls the peg's axis onto the tracked hole's axis near the hole (optional assistance).
struct FixtureConfig {
  bool enabled = true;
  double capture_radius_m = 0.03;  // lateral distance from the hole's axis where it acts
  double capture_height_m = 0.08;  // ... and height above the mouth
  double lateral_gain_1_s = 3.0;   // lateral velocity per m of offset
  double angular_gain_1_s = 3.0;   // angular velocity per rad of axis misalignment
  double max_speed_m_s = 0.02;     // of its lateral pull
};

struct TeleopConfig {
  JoystickFrame twist_frame = fov::JoystickFrame::kCamera;
  TeleopLimits limits;
  FixtureConfig fixture;
  /// No event for this long: the input is stale and the tool stops (s).
  double input_timeout_s = 0.25;
  /// The FoV optimizer drives the yaw at the start (else the operator has it).
  bool fov_drives_yaw = true;
};

/// Loads a teleop file; throws samfov::Error naming the file and the key. An empty file gives
/// the defaults.
TeleopConfig loadTeleopConfig(const std::string& path);
/// models/teleop/default.yaml (samfov::dataPath).
std::string defaultTeleopConfigPath();

}  // namespace samfov::teleop
