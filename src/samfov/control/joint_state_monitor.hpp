#pragma once
/// @file
/// Plausibility checks of the measured joint state, between the robot and the controller
/// (docs/architecture.md, Safety: sensor faults). Real-time: allocation-free, never throws.
///
/// - A **jump**: a joint that moved farther in one period than its velocity limit allows
///   (|q_k - q_k-1| > jump_factor * v_max * dt) is a spike; its reading is replaced by the
///   prediction q_k-1 + qd_k-1 dt for that period. A jump that persists for max_jump_periods is
///   not a spike but a sensor fault (latched).
/// - A **stale** joint: its q repeated bit for bit for stale_periods periods while its measured
///   rate says it moves (|qd| > stale_rate) is a frozen encoder (latched).
/// A latched fault stays until reset(); the loop then sends the safe command
/// (ControlStatus::kSafeSensorFault). Non-finite readings are left to the controller, which
/// answers them with kSafeNonFiniteInput; the first finite reading after them starts afresh.

#include "samfov/control/robot_interface.hpp"
#include "samfov/model/robot_model.hpp"

namespace samfov {

struct JointStateMonitorConfig {
  double jump_factor = 3.0;  // x the velocity limit's motion in one period
  int max_jump_periods = 5;  // a spike lasts at most this long; longer is a fault
  int stale_periods = 50;    // 50 ms at 1 kHz
  double stale_rate = 0.05;  // rad/s: a joint moving at least this fast must change its reading
};

enum class SensorCheck {
  kOk = 0,
  kSpikeRejected,  // a jump was replaced by the prediction this period
  kFault,          // latched: a frozen reading or a persistent jump
};

class JointStateMonitor {
 public:
  JointStateMonitor(const RobotModel& model, double period_s,
                    const JointStateMonitorConfig& config = JointStateMonitorConfig());
  /// Forgets the history and clears a latched fault (the next reading is taken as it is).
  void reset();
  /// Checks `state` and repairs a spike in place; returns the most severe finding.
  SensorCheck filter(RobotState& state) noexcept;
  bool faultLatched() const { return fault_joint_ >= 0; }
  /// The joint whose reading failed, or -1.
  int faultJoint() const { return fault_joint_; }
  /// Spikes rejected since the last reset().
  long spikesRejected() const { return spikes_; }

 private:
  JointStateMonitorConfig config_;
  VectorN max_step_;  // jump_factor * v_max * dt per joint
  double period_s_;
  bool have_previous_ = false;
  VectorN q_prev_ = VectorN::Zero();
  VectorN qd_prev_ = VectorN::Zero();
  int jump_count_[kDof] = {};
  int same_count_[kDof] = {};
  int fault_joint_ = -1;
  long spikes_ = 0;
};

}  // namespace samfov
