#pragma once
/// @file
/// One control step of a closed-loop run, as the log and the metrics see it. The state is the
/// simulated truth (not the possibly noisy measurement the controller reads).

#include "samfov/core/types.hpp"

namespace samfov::mission {

struct StepSample {
  double t = 0.0;                 // s
  VectorN q = VectorN::Zero();    // true joint angles, rad
  VectorN qd = VectorN::Zero();   // true joint rates, rad/s
  VectorN tau = VectorN::Zero();  // commanded torques, Nm (tau[0] is the admittance input in
                                  // admittance mode, where the base is velocity driven)
  Eigen::Vector3d p_W_E = Eigen::Vector3d::Zero();  // tool-tip position (truth), m
  Eigen::Quaterniond q_W_E = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p_W_Ed = Eigen::Vector3d::Zero();  // desired tool-tip position, m
  Eigen::Quaterniond q_W_Ed = Eigen::Quaterniond::Identity();
  double yaw_des = 0.0;             // shaped yaw reference, rad
  double yaw_target = 0.0;          // unshaped set-point, rad
  double base_yaw_rate_ref = 0.0;   // rad/s sent to the base's inner loop (admittance mode)
  int status = 0;                   // controller status code (see summary.json status_names)
  double lambda_offdiag_rel = 0.0;  // max |off-diagonal block of Lambda| / max |Lambda|
  double platform_roll = 0.0;       // true tilt of the suspended platform, rad (0 if fixed)
  double platform_pitch = 0.0;      // rad
  bool finite = true;               // every number of the step was finite
};

}  // namespace samfov::mission
