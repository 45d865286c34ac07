#pragma once
/// @file
/// Faults injected between the controller and the robot (issue 14; scenario key `faults`,
/// datasets/scenarios/README.md): a RobotInterface that wraps another and corrupts what the
/// controller reads or what the robot receives, at given times. The truth (the wrapped
/// simulator) is untouched, so the run's metrics show what the fault did.

#include <limits>
#include <string>
#include <vector>

#include "samfov/control/robot_interface.hpp"
#include "samfov/model/robot_model.hpp"

namespace samfov {

enum class FaultKind {
  // Sensor faults (what read() returns)
  kFrozenJoint,    // q[joint] keeps its value from the fault's start
  kNanReading,     // q[joint] (or qd[joint] with `rate`) is NaN
  kSpike,          // q[joint] += value for the fault's duration (one period by default)
  kDroppedPeriod,  // write() is skipped: the robot keeps the previous command
  // Actuator faults (what the robot applies)
  kTorqueLimit,  // |tau[joint]| is clamped to value * the URDF effort limit
  kBaseStall,    // the base does not follow: yaw-rate reference 0 (velocity base) or tau[0] 0
                 // (torque base), and the state reports base_rate_saturated
};

struct Fault {
  FaultKind kind = FaultKind::kSpike;
  double at_s = 0.0;
  double duration_s = 0.0;  // 0: one control period
  int joint = 0;
  double value = 0.0;  // spike size (rad) or torque-limit scale
  bool rate = false;   // kNanReading: corrupt qd instead of q
};

/// Stable names of the kinds, as in the scenario key (frozen_joint, nan_reading, spike,
/// dropped_period, torque_limit, base_stall).
const char* toString(FaultKind kind);

class FaultInjector final : public RobotInterface {
 public:
  FaultInjector(RobotInterface& robot, const RobotModel& model, std::vector<Fault> faults);
  BaseMode baseMode() const override { return robot_.baseMode(); }
  double period() const override { return robot_.period(); }
  RobotState read() override;
  void write(const RobotCommand& command) override;
  void advance() override { robot_.advance(); }
  /// Control periods in which some fault acted.
  long faultyPeriods() const { return faulty_periods_; }

 private:
  bool active(const Fault& f, double t) const;
  void markFaulty();

  RobotInterface& robot_;
  VectorN effort_limits_;
  std::vector<Fault> faults_;
  std::vector<double> frozen_value_;  // per fault, the frozen reading (NaN until it starts)
  double time_s_ = 0.0;               // of the last read()
  double last_faulty_time_s_ = std::numeric_limits<double>::quiet_NaN();
  long faulty_periods_ = 0;
};

}  // namespace samfov
