#pragma once
/// @file
/// A minimum-jerk tool-tip path from a start pose to a target pose: straight line in position,
/// constant-axis rotation R(s) = R_0 exp(s [w]x), with the quintic time law s(t). It supplies the
/// desired pose, body twist and body acceleration of the desired frame Ed that task 1 tracks
/// (TaskReferences, linear first, Ed axes). Allocation-free.

#include "samfov/control/task_references.hpp"

namespace samfov::mission {

class EeTrajectory {
 public:
  /// Holds `T_W_start` at rest.
  explicit EeTrajectory(const Eigen::Isometry3d& T_W_start = Eigen::Isometry3d::Identity());
  /// Moves from the held pose to `T_W_target` during [start_s, start_s + duration_s].
  void plan(const Eigen::Isometry3d& T_W_target, double start_s, double duration_s);
  /// Writes T_W_Ed, V_d and Vdot_d of time t into `references`.
  void evaluate(double t, TaskReferences& references) const;

 private:
  Eigen::Vector3d p_start_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_start_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d delta_p_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation_vector_ = Eigen::Vector3d::Zero();  // log(R_start^T R_target)
  double start_s_ = 0.0;
  double duration_s_ = 0.0;
};

}  // namespace samfov::mission
