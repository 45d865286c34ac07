#include "samfov/teleop/tool_reference.hpp"

#include <algorithm>
#include <cmath>

namespace samfov::teleop {
namespace {

Eigen::Vector3d clampNorm(const Eigen::Vector3d& v, double max_norm) {
  const double n = v.norm();
  return n > max_norm && n > 0.0 ? Eigen::Vector3d(v * (max_norm / n)) : v;
}

/// A non-finite command is no command.
Eigen::Vector3d finiteOrZero(const Eigen::Vector3d& v) {
  return v.allFinite() ? v : Eigen::Vector3d::Zero();
}

}  // namespace

void ToolReference::reset(const Eigen::Isometry3d& T_W_E, const Eigen::Vector3d& v_W,
                          const Eigen::Vector3d& w_W) {
  T_W_E_ = T_W_E;
  v_W_ = finiteOrZero(v_W);
  w_W_ = finiteOrZero(w_W);
  a_W_.setZero();
  alpha_W_.setZero();
}

void ToolReference::step(double dt, const Eigen::Vector3d& v_cmd_W,
                         const Eigen::Vector3d& w_cmd_W) {
  if (!(dt > 0.0)) return;
  const TeleopLimits& L = limits_;
  Eigen::Vector3d v_target = clampNorm(finiteOrZero(v_cmd_W), L.linear_speed_m_s);
  const Eigen::Vector3d w_target = clampNorm(finiteOrZero(w_cmd_W), L.angular_speed_rad_s);
  // Towards a workspace face, no faster than what stops at the face: v <= sqrt(2 a d).
  const Eigen::Vector3d& p = T_W_E_.translation();
  for (int i = 0; i < 3; ++i) {
    const double up = std::max(0.0, L.workspace_max[i] - p[i]);
    const double down = std::max(0.0, p[i] - L.workspace_min[i]);
    v_target[i] = std::clamp(v_target[i], -std::sqrt(2.0 * L.linear_accel_m_s2 * down),
                             std::sqrt(2.0 * L.linear_accel_m_s2 * up));
  }
  const Eigen::Vector3d v_new = v_W_ + clampNorm(v_target - v_W_, L.linear_accel_m_s2 * dt);
  const Eigen::Vector3d w_new = w_W_ + clampNorm(w_target - w_W_, L.angular_accel_rad_s2 * dt);
  a_W_ = (v_new - v_W_) / dt;
  alpha_W_ = (w_new - w_W_) / dt;
  v_W_ = v_new;
  w_W_ = w_new;
  Eigen::Vector3d p_new = p + v_W_ * dt;
  for (int i = 0; i < 3; ++i) {
    if (p_new[i] > L.workspace_max[i] || p_new[i] < L.workspace_min[i]) {
      p_new[i] = std::clamp(p_new[i], L.workspace_min[i], L.workspace_max[i]);
      v_W_[i] = 0.0;
    }
  }
  T_W_E_.translation() = p_new;
  const double angle = w_W_.norm() * dt;
  if (angle > 0.0) {
    T_W_E_.linear() =
        (Eigen::AngleAxisd(angle, w_W_.normalized()) * Eigen::Quaterniond(T_W_E_.linear()))
            .normalized()
            .toRotationMatrix();
  }
}

void ToolReference::limitLead(const Eigen::Vector3d& p_tip_W, double max_lead_m) {
  if (!p_tip_W.allFinite() || !(max_lead_m > 0.0)) return;
  const Eigen::Vector3d d = T_W_E_.translation() - p_tip_W;
  const double n = d.norm();
  if (n <= max_lead_m) return;
  const Eigen::Vector3d u = d / n;
  T_W_E_.translation() = p_tip_W + max_lead_m * u;
  const double away = v_W_.dot(u);
  if (away > 0.0) v_W_ -= away * u;
}

void ToolReference::writeTo(TaskReferences& references) const {
  const Eigen::Matrix3d R_E_W = T_W_E_.linear().transpose();
  references.T_W_Ed = T_W_E_;
  references.V_d << R_E_W * v_W_, R_E_W * w_W_;
  // d/dt (R^T v) = R^T a - w_b x v_b and d/dt (R^T w) = R^T alpha (w_b x w_b = 0).
  const Eigen::Vector3d v_b = R_E_W * v_W_, w_b = R_E_W * w_W_;
  references.Vdot_d << R_E_W * a_W_ - w_b.cross(v_b), R_E_W * alpha_W_;
}

}  // namespace samfov::teleop
