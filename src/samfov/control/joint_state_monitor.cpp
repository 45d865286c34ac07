#include "samfov/control/joint_state_monitor.hpp"

#include <cmath>

namespace samfov {

JointStateMonitor::JointStateMonitor(const RobotModel& model, double period_s,
                                     const JointStateMonitorConfig& config)
    : config_(config),
      max_step_(model.velocityLimits() * (config.jump_factor * period_s)),
      period_s_(period_s) {}

void JointStateMonitor::reset() {
  have_previous_ = false;
  for (int j = 0; j < kDof; ++j) jump_count_[j] = same_count_[j] = 0;
  fault_joint_ = -1;
  spikes_ = 0;
}

SensorCheck JointStateMonitor::filter(RobotState& state) noexcept {
  if (!state.q.allFinite() || !state.qd.allFinite()) {
    // The controller's case. The next finite reading starts a new history: the arm moved
    // while the readings were missing, and that motion is not a jump.
    have_previous_ = false;
    return faultLatched() ? SensorCheck::kFault : SensorCheck::kOk;
  }
  SensorCheck result = SensorCheck::kOk;
  if (have_previous_) {
    for (int j = 0; j < kDof; ++j) {
      const double predicted = q_prev_[j] + qd_prev_[j] * period_s_;
      if (std::abs(state.q[j] - q_prev_[j]) > max_step_[j]) {
        if (++jump_count_[j] > config_.max_jump_periods) {
          if (fault_joint_ < 0) fault_joint_ = j;
        } else {
          state.q[j] = predicted;
          ++spikes_;
          result = SensorCheck::kSpikeRejected;
        }
      } else {
        jump_count_[j] = 0;
      }
      if (state.q[j] == q_prev_[j] && std::abs(state.qd[j]) > config_.stale_rate) {
        if (++same_count_[j] >= config_.stale_periods && fault_joint_ < 0) fault_joint_ = j;
      } else {
        same_count_[j] = 0;
      }
    }
  }
  // The history follows the repaired reading, so one spike is not taken for the new normal.
  q_prev_ = state.q;
  qd_prev_ = state.qd;
  have_previous_ = true;
  return faultLatched() ? SensorCheck::kFault : result;
}

}  // namespace samfov
