#pragma once
/// @file
/// Task 1's reference under teleoperation: the tool-tip pose integrated from the commanded
/// twist, with the speed, acceleration and workspace limits of TeleopLimits. A zero command
/// (deadman released, a stale or lost input) decelerates at the acceleration limit, so the
/// reference stops within v^2 / (2 a) of where the command ended (5 mm from full speed with the
/// defaults) and then holds. Near a workspace face the speed towards it is limited to
/// sqrt(2 a d), so the reference stops at the face instead of hitting it.
/// Real-time safe: fixed-size, no allocation.

#include <Eigen/Geometry>

#include "samfov/control/task_references.hpp"
#include "samfov/teleop/teleop_config.hpp"

namespace samfov::teleop {

class ToolReference {
 public:
  explicit ToolReference(const TeleopLimits& limits) : limits_(limits) {}

  /// At T_W_E with the given twist (W): at rest by default; a hand-over from the autonomy
  /// passes its reference's twist so the stop that follows is smooth.
  void reset(const Eigen::Isometry3d& T_W_E, const Eigen::Vector3d& v_W = Eigen::Vector3d::Zero(),
             const Eigen::Vector3d& w_W = Eigen::Vector3d::Zero());
  /// Advances by dt towards the commanded twist of the tool tip (v_W m/s, w_W rad/s, in W).
  void step(double dt, const Eigen::Vector3d& v_cmd_W, const Eigen::Vector3d& w_cmd_W);
  /// Keeps the reference within max_lead_m of the believed tip p_tip_W: in contact the
  /// impedance's force is about K times the lead, so this bounds what the operator can push
  /// with (15 N at the default 1000 N/m and 15 mm). The speed away from the tip is removed.
  void limitLead(const Eigen::Vector3d& p_tip_W, double max_lead_m);
  /// Writes T_W_Ed and the body twist and acceleration of Ed.
  void writeTo(TaskReferences& references) const;

  const Eigen::Isometry3d& pose() const { return T_W_E_; }
  const Eigen::Vector3d& linearVelocity() const { return v_W_; }
  const Eigen::Vector3d& angularVelocity() const { return w_W_; }
  bool atRest() const { return v_W_.squaredNorm() < 1e-14 && w_W_.squaredNorm() < 1e-14; }
  const TeleopLimits& limits() const { return limits_; }

 private:
  TeleopLimits limits_;
  Eigen::Isometry3d T_W_E_ = Eigen::Isometry3d::Identity();
  Eigen::Vector3d v_W_ = Eigen::Vector3d::Zero(), w_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_W_ = Eigen::Vector3d::Zero(), alpha_W_ = Eigen::Vector3d::Zero();
};

}  // namespace samfov::teleop
