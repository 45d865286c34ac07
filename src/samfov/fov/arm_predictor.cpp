#include "samfov/fov/arm_predictor.hpp"

#include <cmath>

#include "samfov/model/kinematics.hpp"

namespace samfov::fov {

const char* toString(PredictionStatus status) {
  switch (status) {
    case PredictionStatus::kOk:
      return "ok";
    case PredictionStatus::kJointLimit:
      return "joint_limit";
    case PredictionStatus::kDegenerate:
      return "degenerate";
    case PredictionStatus::kNotConverged:
      return "not_converged";
    case PredictionStatus::kNonFinite:
      return "non_finite";
  }
  return "unknown";
}

ArmPredictor::ArmPredictor(const RobotModel& model, const ArmPredictorOptions& options)
    : model_(model), options_(options) {
  for (int i = 0; i < kDof; ++i) {
    lower_[i] = model.bodies[i].limits.lower + options.limit_margin_rad;
    upper_[i] = model.bodies[i].limits.upper - options.limit_margin_rad;
  }
}

void ArmPredictor::reset(const VectorN& q_start) noexcept {
  q_start_ = q_start;
  forwardKinematics(model_, data_, q_start);
  T_W_E_held_ = framePose(model_, data_, model_.ee_frame);
}

bool ArmPredictor::flowDirection(const VectorN& q, VectorN* dq_dpsi) noexcept {
  forwardKinematics(model_, data_, q);
  Matrix6N J1;
  frameBodyJacobian(model_, data_, model_.ee_frame, J1);
  // [J1; e_E1^T] dq = 0 with dq[0] = 1: solve for the other seven joint rates.
  Eigen::Matrix<double, 7, 7> A = Eigen::Matrix<double, 7, 7>::Zero();
  Eigen::Matrix<double, 7, 1> b = Eigen::Matrix<double, 7, 1>::Zero();
  A.topRows<6>() = J1.rightCols<7>();
  A(6, kElbowJoint - 1) = 1.0;
  b.head<6>() = -J1.col(0);
  const Eigen::PartialPivLU<Eigen::Matrix<double, 7, 7>> lu(A);
  if (!(std::abs(lu.determinant()) > 1e-12)) return false;
  (*dq_dpsi)[0] = 1.0;
  dq_dpsi->tail<7>() = lu.solve(b);
  return dq_dpsi->allFinite();
}

bool ArmPredictor::correct(VectorN& q, double* position_error, double* rotation_error) noexcept {
  constexpr int kMaxIterations = 6;
  Matrix6N J1;
  for (int it = 0;; ++it) {
    forwardKinematics(model_, data_, q);
    const Vector6 e = bodyPoseError(framePose(model_, data_, model_.ee_frame), T_W_E_held_);
    *position_error = e.head<3>().norm();
    *rotation_error = e.tail<3>().norm();
    if (*position_error < 1e-13 && *rotation_error < 1e-13) return true;
    if (it >= options_.corrector_iterations &&
        (it == kMaxIterations || (*position_error < 1e-10 && *rotation_error < 1e-10)))
      return true;
    frameBodyJacobian(model_, data_, model_.ee_frame, J1);
    // The yaw is the parameter and E1 is held: the six other arm joints correct (a square
    // Newton step).
    Matrix6 A;
    int c = 0;
    for (int j = 1; j < kDof; ++j) {
      if (j != kElbowJoint) A.col(c++) = J1.col(j);
    }
    const Eigen::PartialPivLU<Matrix6> lu(A);
    if (!(std::abs(lu.determinant()) > 1e-12)) return false;
    const Vector6 dq = lu.solve(e);
    c = 0;
    for (int j = 1; j < kDof; ++j) {
      if (j != kElbowJoint) q[j] += dq[c++];
    }
  }
}

ArmPrediction ArmPredictor::hold(const VectorN& q_in) noexcept {
  ArmPrediction out;
  out.q = q_in;
  if (!q_in.allFinite()) return out;
  VectorN q = q_in;
  if (!correct(q, &out.tool_position_error_m, &out.tool_rotation_error_rad)) {
    out.status = PredictionStatus::kDegenerate;
    return out;
  }
  return finish(q, out);
}

ArmPrediction ArmPredictor::finish(const VectorN& q, ArmPrediction out) const noexcept {
  out.q = q;
  out.status = (out.tool_position_error_m < 1e-6 && out.tool_rotation_error_rad < 1e-5)
                   ? PredictionStatus::kOk
                   : PredictionStatus::kNotConverged;
  for (int i = 1; i < kDof; ++i) {
    if (q[i] < lower_[i] || q[i] > upper_[i]) out.status = PredictionStatus::kJointLimit;
  }
  if (q[0] < model_.bodies[0].limits.lower || q[0] > model_.bodies[0].limits.upper)
    out.status = PredictionStatus::kJointLimit;
  return out;
}

ArmPrediction ArmPredictor::predictFrom(const VectorN& q_from, double psi) noexcept {
  ArmPrediction out;
  out.q = q_from;
  if (!q_from.allFinite() || !std::isfinite(psi)) return out;
  const double span = psi - q_from[0];
  const int steps =
      std::max(1, static_cast<int>(std::ceil(std::abs(span) / options_.max_step_rad)));
  const double h = span / steps;
  VectorN q = q_from;
  VectorN k1, k2, k3, k4;
  for (int s = 0; s < steps && span != 0.0; ++s) {
    if (!flowDirection(q, &k1) || !flowDirection(q + 0.5 * h * k1, &k2) ||
        !flowDirection(q + 0.5 * h * k2, &k3) || !flowDirection(q + h * k3, &k4)) {
      out.status = PredictionStatus::kDegenerate;
      out.q = q;
      return out;
    }
    q += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    q[0] = q_from[0] + (s + 1) * h;  // exact in the parameter
    if (!correct(q, &out.tool_position_error_m, &out.tool_rotation_error_rad)) {
      out.status = PredictionStatus::kDegenerate;
      out.q = q;
      return out;
    }
    if (!q.allFinite()) {
      out.status = PredictionStatus::kNonFinite;
      return out;
    }
    for (int i = 1; i < kDof; ++i) {
      if (q[i] < lower_[i] || q[i] > upper_[i]) {
        out.status = PredictionStatus::kJointLimit;
        out.q = q;
        return out;
      }
    }
  }
  if (span == 0.0 && !correct(q, &out.tool_position_error_m, &out.tool_rotation_error_rad)) {
    out.status = PredictionStatus::kDegenerate;
    return out;
  }
  return finish(q, out);
}

}  // namespace samfov::fov
