#pragma once
/// @file
/// Inverse kinematics of one frame: damped least squares (Levenberg-Marquardt) on the body-frame
/// pose error, inside the joint limits, with the redundancy resolved towards a preferred posture.
///
/// samfov uses it off-line, to choose start configurations and to answer "which arm
/// configuration keeps the end effector where it is when the base has turned by psi" (the
/// self-motion the secondary task excites). Fixed-size and allocation-free, so it may also run
/// beside the control loop, but it is iterative and has no real-time bound.

#include <array>

#include "samfov/model/robot_data.hpp"
#include "samfov/model/robot_model.hpp"

namespace samfov {

struct IkOptions {
  int max_iterations = 500;
  double position_tolerance_m = 1e-10;
  double rotation_tolerance_rad = 1e-10;
  /// Levenberg-Marquardt damping (m or rad): keeps the step bounded near singularities.
  double damping = 1e-3;
  /// The solution stays this far inside each joint's URDF limits.
  double limit_margin_rad = 0.05;
  /// Joints the solver may not move (e.g. the base yaw, which the platform sets).
  std::array<bool, kDof> locked{};
  /// Null-space pull towards this posture (rad), with this gain per iteration (0 disables).
  VectorN preferred_q = VectorN::Zero();
  double posture_gain = 0.0;
};

enum class IkStatus {
  kConverged,      ///< Position and rotation errors below the tolerances.
  kMaxIterations,  ///< Best iterate returned; the target may be out of reach.
  kNonFinite,      ///< Non-finite input.
};

struct IkResult {
  IkStatus status = IkStatus::kNonFinite;
  VectorN q = VectorN::Zero();
  double position_error_m = 0.0;
  double rotation_error_rad = 0.0;
  int iterations = 0;
};

/// q such that framePose(frame) = T_W_target, starting from q_init (which also picks the
/// solution branch). Locked joints keep their q_init value; q_init is clamped into the limits.
IkResult solveFramePoseIk(const RobotModel& model, RobotData& data, int frame,
                          const Eigen::Isometry3d& T_W_target, const VectorN& q_init,
                          const IkOptions& options = {}) noexcept;

}  // namespace samfov
