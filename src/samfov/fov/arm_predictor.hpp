#pragma once
/// @file
/// Which arm configuration the hierarchical controller reaches when it turns the base to a yaw
/// psi while holding the tool tip.
///
/// Not any inverse-kinematics solution: the controller's desired joint velocity is the one with
/// V1 = 0 (tool held), V2 = the yaw rate and V3 = qd[E1] = 0 (task 3 damps E1 towards rest;
/// HierarchicalController builds nu_d from exactly these, eqs. 18-20). With 8 joints that
/// leaves one direction per yaw rate, the self-motion with E1 held,
///   dq/dpsi = d,  [J1; e_E1^T] d = 0,  d[0] = 1.
/// The predictor integrates this flow in psi with RK4 (continuation: it stays on the branch the
/// controller is on), and after each step pulls the tool tip back onto its held pose by Newton
/// steps on the six other arm joints (yaw and E1 fixed), which removes integration drift. A yaw
/// at which a joint comes within the limit margin, or at which the flow degenerates (the
/// 7x7 system is singular: the yaw cannot turn without the tool or E1), is infeasible, and so
/// is every yaw beyond it. Checked against the closed loop in the simulator
/// (tests/integration/fov/test_sim_prediction.cpp).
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
  /// The status of a corrected configuration: held pose and joint limits.
  ArmPrediction finish(const VectorN& q, ArmPrediction out) const noexcept;

  const RobotModel& model_;
  ArmPredictorOptions options_;
  RobotData data_;
  VectorN lower_, upper_;
  VectorN q_start_ = VectorN::Zero();
  Eigen::Isometry3d T_W_E_held_ = Eigen::Isometry3d::Identity();
};

}  // namespace samfov::fov
