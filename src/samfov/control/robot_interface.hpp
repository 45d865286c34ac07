#pragma once
/// @file
/// The one way the closed loop reaches a robot: read the state, write a command, advance one
/// control period. The Bullet simulator implements it; so could SAM's hardware driver.

#include "samfov/core/types.hpp"

namespace samfov {

/// How the base yaw joint is actuated (paper III-B and III-C).
enum class BaseMode {
  kTorque,    // tau[0] is a yaw torque
  kVelocity,  // an inner loop tracks base_yaw_rate_ref; tau[0] is ignored
};

/// The platform's IMU: the measured tilt of the yaw axis in W, R_W_S = Rx(roll) Ry(pitch) (the
/// suspension's roll and pitch; the controller's model lives in the untilted suspension frame S).
/// A reading with a non-finite entry counts as no IMU for that control period.
struct PlatformImu {
  bool valid = false;  // false: no IMU (a platform fixed to the world, or the IMU not used)
  double roll = 0.0, pitch = 0.0;            // rad
  double roll_rate = 0.0, pitch_rate = 0.0;  // rad/s (d/dt of the angles)
};

struct RobotState {
  double time_s = 0.0;
  VectorN q = VectorN::Zero();       // measured (may carry sensor noise)
  VectorN qd = VectorN::Zero();      // measured
  bool base_rate_saturated = false;  // the base's inner velocity loop hit its torque limit
  PlatformImu imu;                   // the platform's tilt, when the robot has an IMU
};

struct RobotCommand {
  VectorN tau = VectorN::Zero();   // joint torques, Nm (tau[0] used only in BaseMode::kTorque)
  double base_yaw_rate_ref = 0.0;  // rad/s, used only in BaseMode::kVelocity
};

class RobotInterface {
 public:
  virtual ~RobotInterface() = default;
  virtual BaseMode baseMode() const = 0;
  /// Control period, s (1e-3 for SAM).
  virtual double period() const = 0;
  virtual RobotState read() = 0;
  virtual void write(const RobotCommand& command) = 0;
  /// Applies the last command for one period (the simulator steps physics; hardware waits for
  /// the next cycle).
  virtual void advance() = 0;
};

}  // namespace samfov
