#include "samfov/teleop/operator_frame.hpp"

#include <algorithm>
#include <cmath>

namespace samfov::teleop {

Eigen::Matrix3d operatorAxesInWorld(JoystickFrame frame, const Eigen::Matrix3d& R_W_P,
                                    const Eigen::Isometry3d& T_W_C) {
  switch (frame) {
    case JoystickFrame::kWorld:
      return Eigen::Matrix3d::Identity();
    case JoystickFrame::kBase:
      return R_W_P;
    case JoystickFrame::kCamera: {
      // Right = x_C, up = -y_C, and z = right x up = -z_C (towards the camera): a right-handed
      // frame, so the rotation axes keep their sense.
      const Eigen::Matrix3d& R = T_W_C.linear();
      Eigen::Matrix3d F;
      F.col(0) = R.col(0);
      F.col(1) = -R.col(1);
      F.col(2) = -R.col(2);
      return F;
    }
  }
  return Eigen::Matrix3d::Identity();
}

StickImageDirections stickImageDirections(const CameraModel& cam0, const Eigen::Isometry3d& T_W_C,
                                          const Eigen::Vector3d& p_W,
                                          const Eigen::Matrix3d& R_W_F) {
  StickImageDirections out;
  const Eigen::Isometry3d T_C_W = T_W_C.inverse();
  const Eigen::Vector3d p_C = T_C_W * p_W;
  Eigen::Vector2d uv;
  Eigen::Matrix<double, 2, 3> J_uv_p;
  if (p_C.z() <= 1e-3 || !project(cam0, p_C, &uv, &J_uv_p)) return out;
  const Eigen::Matrix<double, 2, 3> J = J_uv_p * T_C_W.linear();
  out.right_px_per_m = J * R_W_F.col(0);
  out.up_px_per_m = J * R_W_F.col(1);
  const double na = out.right_px_per_m.norm(), nb = out.up_px_per_m.norm();
  if (na < 1e-9 || nb < 1e-9) return out;
  out.valid = true;
  const Eigen::Vector2d a = out.right_px_per_m / na, b = out.up_px_per_m / nb;
  out.angle_deg = std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180.0 / M_PI;
  out.mirrored = a.x() * b.y() - a.y() * b.x() > 0.0;
  // Image up is (0, -1).
  out.up_error_deg = std::atan2(b.x(), -b.y()) * 180.0 / M_PI;
  return out;
}

}  // namespace samfov::teleop
