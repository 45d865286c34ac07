#include "samfov/model/inverse_kinematics.hpp"

#include <cmath>

#include "samfov/model/kinematics.hpp"

namespace samfov {

IkResult solveFramePoseIk(const RobotModel& model, RobotData& data, int frame,
                          const Eigen::Isometry3d& T_W_target, const VectorN& q_init,
                          const IkOptions& options) noexcept {
  IkResult result;
  if (!q_init.allFinite() || !T_W_target.matrix().allFinite() || frame < 0 ||
      frame >= static_cast<int>(model.frames.size())) {
    return result;
  }
  VectorN lower, upper;
  for (int i = 0; i < kDof; ++i) {
    const JointLimits& lim = model.bodies[i].limits;
    lower[i] = lim.lower + options.limit_margin_rad;
    upper[i] = lim.upper - options.limit_margin_rad;
    if (lower[i] > upper[i]) lower[i] = upper[i] = 0.5 * (lim.lower + lim.upper);
  }
  VectorN q = q_init;
  for (int i = 0; i < kDof; ++i) {
    if (!options.locked[i]) q[i] = std::min(std::max(q[i], lower[i]), upper[i]);
  }

  Matrix6N J;
  const double lambda2 = options.damping * options.damping;
  for (result.iterations = 0; result.iterations <= options.max_iterations; ++result.iterations) {
    forwardKinematics(model, data, q);
    const Vector6 e = bodyPoseError(framePose(model, data, frame), T_W_target);
    result.position_error_m = e.head<3>().norm();
    result.rotation_error_rad = e.tail<3>().norm();
    if (result.position_error_m < options.position_tolerance_m &&
        result.rotation_error_rad < options.rotation_tolerance_rad) {
      result.status = IkStatus::kConverged;
      result.q = q;
      return result;
    }
    if (result.iterations == options.max_iterations) break;
    frameBodyJacobian(model, data, frame, J);
    for (int i = 0; i < kDof; ++i) {
      if (options.locked[i]) J.col(i).setZero();
    }
    // dq = J^T (J J^T + lambda^2 I)^-1 e, plus the posture pull projected into J's null space.
    const Eigen::LDLT<Matrix6> JJt(J * J.transpose() + lambda2 * Matrix6::Identity());
    VectorN dq = J.transpose() * JJt.solve(e);
    // The pull stops near the target: its damped projection leaks O(lambda^2) into the task,
    // and without it the last Gauss-Newton steps converge quadratically.
    if (options.posture_gain > 0.0 && e.norm() > 1e-6) {
      VectorN pull = options.posture_gain * (options.preferred_q - q);
      for (int i = 0; i < kDof; ++i) {
        if (options.locked[i]) pull[i] = 0.0;
      }
      dq += pull - J.transpose() * JJt.solve(J * pull);
    }
    // Limit the step (linearisation) and stay inside the limits.
    const double step = dq.cwiseAbs().maxCoeff();
    if (step > 0.3) dq *= 0.3 / step;
    for (int i = 0; i < kDof; ++i) {
      if (!options.locked[i]) q[i] = std::min(std::max(q[i] + dq[i], lower[i]), upper[i]);
    }
    if (!q.allFinite()) return result;
  }
  result.status = IkStatus::kMaxIterations;
  result.q = q;
  return result;
}

}  // namespace samfov
