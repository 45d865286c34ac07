#include "samfov/sim/fault_injector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace samfov {

const char* toString(FaultKind kind) {
  switch (kind) {
    case FaultKind::kFrozenJoint:
      return "frozen_joint";
    case FaultKind::kNanReading:
      return "nan_reading";
    case FaultKind::kSpike:
      return "spike";
    case FaultKind::kDroppedPeriod:
      return "dropped_period";
    case FaultKind::kTorqueLimit:
      return "torque_limit";
    case FaultKind::kBaseStall:
      return "base_stall";
  }
  return "unknown";
}

FaultInjector::FaultInjector(RobotInterface& robot, const RobotModel& model,
                             std::vector<Fault> faults)
    : robot_(robot),
      effort_limits_(model.effortLimits()),
      faults_(std::move(faults)),
      frozen_value_(faults_.size(), std::numeric_limits<double>::quiet_NaN()) {}

bool FaultInjector::active(const Fault& f, double t) const {
  // Half a period of slack, so that a fault "at" a control instant hits that instant.
  const double eps = 0.5 * robot_.period();
  const double length = f.duration_s > 0.0 ? f.duration_s : robot_.period();
  return t >= f.at_s - eps && t < f.at_s + length - eps;
}

void FaultInjector::markFaulty() {
  if (time_s_ == last_faulty_time_s_) return;  // once per period
  last_faulty_time_s_ = time_s_;
  ++faulty_periods_;
}

RobotState FaultInjector::read() {
  RobotState state = robot_.read();
  time_s_ = state.time_s;
  bool any = false;
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    const Fault& f = faults_[i];
    if (!active(f, state.time_s)) continue;
    switch (f.kind) {
      case FaultKind::kFrozenJoint:
        if (std::isnan(frozen_value_[i])) frozen_value_[i] = state.q[f.joint];
        state.q[f.joint] = frozen_value_[i];
        break;
      case FaultKind::kNanReading:
        (f.rate ? state.qd : state.q)[f.joint] = std::numeric_limits<double>::quiet_NaN();
        break;
      case FaultKind::kSpike:
        state.q[f.joint] += f.value;
        break;
      case FaultKind::kBaseStall:
        state.base_rate_saturated = true;
        break;
      default:
        continue;  // acts on write()
    }
    any = true;
  }
  if (any) markFaulty();
  return state;
}

void FaultInjector::write(const RobotCommand& command) {
  RobotCommand out = command;
  bool any = false;
  for (const Fault& f : faults_) {
    if (!active(f, time_s_)) continue;
    switch (f.kind) {
      case FaultKind::kDroppedPeriod:
        markFaulty();
        return;  // lost on the way: the robot holds the previous command
      case FaultKind::kTorqueLimit: {
        const double limit = f.value * effort_limits_[f.joint];
        out.tau[f.joint] = std::clamp(out.tau[f.joint], -limit, limit);
        any = true;
        break;
      }
      case FaultKind::kBaseStall:
        if (robot_.baseMode() == BaseMode::kVelocity) {
          out.base_yaw_rate_ref = 0.0;
        } else {
          out.tau[0] = 0.0;
        }
        any = true;
        break;
      default:
        break;
    }
  }
  if (any) markFaulty();
  robot_.write(out);
}

}  // namespace samfov
