#include "samfov/mission/ee_trajectory.hpp"

#include <algorithm>

#include "samfov/core/rotation.hpp"

namespace samfov::mission {

EeTrajectory::EeTrajectory(const Eigen::Isometry3d& T_W_start)
    : p_start_(T_W_start.translation()), R_start_(T_W_start.linear()) {}

void EeTrajectory::plan(const Eigen::Isometry3d& T_W_target, double start_s, double duration_s) {
  delta_p_W_ = T_W_target.translation() - p_start_;
  rotation_vector_ = thetaUFromRotation(R_start_.transpose() * T_W_target.linear());
  start_s_ = start_s;
  duration_s_ = std::max(duration_s, 1e-6);
}

void EeTrajectory::evaluate(double t, TaskReferences& ref) const {
  // Quintic time law s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 and its derivatives.
  double s = 0.0, sd = 0.0, sdd = 0.0;
  if (duration_s_ > 0.0 && t > start_s_) {
    const double T = duration_s_;
    const double tau = std::min(1.0, (t - start_s_) / T);
    const double tau2 = tau * tau, tau3 = tau2 * tau;
    s = tau3 * (10.0 - 15.0 * tau + 6.0 * tau2);
    if (tau < 1.0) {
      sd = 30.0 * tau2 * (1.0 - tau) * (1.0 - tau) / T;
      sdd = 60.0 * tau * (1.0 - 3.0 * tau + 2.0 * tau2) / (T * T);
    }
  }
  const Eigen::Matrix3d R = R_start_ * rotationFromThetaU(s * rotation_vector_);
  ref.T_W_Ed = makePose(R, p_start_ + s * delta_p_W_);
  // Body twist of Ed: v_b = R^T pdot_W, w_b = sdot w (the axis is constant in Ed's axes).
  const Eigen::Vector3d v_body = R.transpose() * (sd * delta_p_W_);
  const Eigen::Vector3d w_body = sd * rotation_vector_;
  ref.V_d << v_body, w_body;
  // d/dt (R^T pdot) = R^T pddot - w_b x (R^T pdot).
  ref.Vdot_d << R.transpose() * (sdd * delta_p_W_) - w_body.cross(v_body), sdd * rotation_vector_;
}

}  // namespace samfov::mission
