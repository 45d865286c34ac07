#pragma once
/// @file
/// Which arm configuration the hierarchical controller reaches when it turns the base to a yaw
/// psi while holding the tool tip.
///
/// Not any inverse-kinematics solution: with the tool held (nu_1 = V1 = 0) and task 3 damping
/// nu_3 to zero, the joints move along the task-2 column of Jbar^-1 (DESIGN.md, Field of view),
///   dq/dpsi = d / d[0],  d = Jbar^-1 e_6 ~ M_w^-1 N_2 e_0 = (I - J1^{M+} J1) M_w^-1 e_0,
/// the dynamically consistent null-space image of a pure yaw torque (eqs. 7-9, with M_w = M in
/// torque mode and M_a = blkdiag(M_adm, M_m) in admittance mode). The predictor integrates this
/// flow in psi with RK4 (continuation: it stays on the branch the controller is on, and E1 moves
/// only as the flow moves it), and after each step pulls the tool tip back onto its held pose by
/// an M_w-weighted Gauss-Newton correction with the yaw locked (which removes integration drift
/// without moving along the self-motion). A yaw at which a joint comes within the limit margin,
/// or at which the flow degenerates (d[0] ~ 0: the yaw cannot turn without the tool), is
/// infeasible, and so is every yaw beyond it.
///
/// Allocation-free and noexcept after construction.

#include "samfov/core/types.hpp"
#include "samfov/model/robot_data.hpp"
#include "samfov/model/robot_model.hpp"

namespace samfov::fov {

struct ArmPredictorOptions {
  double max_step_rad = 0.183259571459405;  // 10.5 deg of yaw per RK4 step
  double limit_margin_rad = 0.05;           // stay this far inside the URDF limits
  int corrector_iterations = 1;  // Newton steps at least; more until the error is below 1e-10
  /// Weighting: false -> M (torque base); true -> M_a with this base inertia (admittance).
  bool admittance_weighting = false;
  double admittance_inertia = 7.2;
};

enum class PredictionStatus {
  kOk,
  kJointLimit,    // a joint would leave its limits (minus the margin) on the way
  kDegenerate,    // the yaw cannot turn in the tool's null space (d[0] ~ 0) or J1 is singular
  kNotConverged,  // the corrector could not hold the tool pose
  kNonFinite,
};
const char* toString(PredictionStatus status);

struct ArmPrediction {
  PredictionStatus status = PredictionStatus::kNonFinite;
  VectorN q = VectorN::Zero();
  double tool_position_error_m = 0.0;  // of the held pose, after the corrector
  double tool_rotation_error_rad = 0.0;
  bool ok() const { return status == PredictionStatus::kOk; }
};

class ArmPredictor {
 public:
  ArmPredictor(const RobotModel& model, const ArmPredictorOptions& options = {});

  /// Sets the configuration the flow starts from; the tool-tip pose T_W_E there is held.
  void reset(const VectorN& q_start) noexcept;
  const VectorN& start() const { return q_start_; }
  const Eigen::Isometry3d& heldToolPose() const { return T_W_E_held_; }

  /// Integrates the flow from (q_from, q_from[0]) to yaw psi (continuation from any already
  /// predicted configuration on the same branch, e.g. a neighbouring grid sample).
  ArmPrediction predictFrom(const VectorN& q_from, double psi) noexcept;
  /// predictFrom(start(), psi).
  ArmPrediction predict(double psi) noexcept { return predictFrom(q_start_, psi); }

  /// Pulls q back onto the held tool pose with q[0] fixed (the corrector alone), e.g. after
  /// interpolating between two predictions; checks the joint limits.
  ArmPrediction hold(const VectorN& q) noexcept;

  /// dq/dpsi at q (the normalised flow direction, d / d[0]); false where degenerate.
  bool flowDirection(const VectorN& q, VectorN* dq_dpsi) noexcept;

  const ArmPredictorOptions& options() const { return options_; }

 private:
  bool correct(VectorN& q, double* position_error, double* rotation_error) noexcept;
  bool weightingInverse(const VectorN& q, MatrixN* W_inv) noexcept;

  const RobotModel& model_;
  ArmPredictorOptions options_;
  RobotData data_;
  VectorN lower_, upper_;
  VectorN q_start_ = VectorN::Zero();
  Eigen::Isometry3d T_W_E_held_ = Eigen::Isometry3d::Identity();
};

}  // namespace samfov::fov
