#include "samfov/perception/camera_model.hpp"

#include <cmath>

#include "samfov/perception/radtan_distortion.hpp"

namespace samfov {

Eigen::Matrix3d CameraModel::K() const {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  K(0, 0) = fx;
  K(1, 1) = fy;
  K(0, 2) = cx;
  K(1, 2) = cy;
  return K;
}

bool CameraModel::hasDistortion() const {
  for (double d : distortion) {
    if (d != 0.0) return true;
  }
  return false;
}

double CameraModel::horizontalFovRad() const { return 2.0 * std::atan(0.5 * width / fx); }

CameraModel makePinholeCamera(int width, int height, double hfov_rad) {
  CameraModel cam;
  cam.width = width;
  cam.height = height;
  cam.fx = 0.5 * width / std::tan(0.5 * hfov_rad);
  cam.fy = cam.fx;
  cam.cx = 0.5 * (width - 1);
  cam.cy = 0.5 * (height - 1);
  return cam;
}

Eigen::Vector2d distortNormalized(const CameraModel& cam, const Eigen::Vector2d& xy) {
  Eigen::Vector2d xd;
  distortRadtan(cam.distortion.data(), xy.x(), xy.y(), &xd.x(), &xd.y());
  return xd;
}

Eigen::Matrix2d distortNormalizedJacobian(const CameraModel& cam, const Eigen::Vector2d& xy) {
  double x_d, y_d, J[4];
  distortRadtan(cam.distortion.data(), xy.x(), xy.y(), &x_d, &y_d, J);
  Eigen::Matrix2d J_xd_xy;
  J_xd_xy << J[0], J[1], J[2], J[3];
  return J_xd_xy;
}

bool undistortNormalized(const CameraModel& cam, const Eigen::Vector2d& xy_distorted,
                         Eigen::Vector2d* xy) {
  Eigen::Vector2d estimate = xy_distorted;
  if (!cam.hasDistortion()) {
    *xy = estimate;
    return true;
  }
  // Gauss-Newton on distort(estimate) = xy_distorted; the Jacobian is near identity for
  // realistic lenses, so this converges in a few steps.
  for (int iteration = 0; iteration < 50; ++iteration) {
    const Eigen::Vector2d residual = distortNormalized(cam, estimate) - xy_distorted;
    if (residual.norm() < 1e-14) {
      *xy = estimate;
      return true;
    }
    const Eigen::Matrix2d J = distortNormalizedJacobian(cam, estimate);
    const Eigen::Vector2d step = J.partialPivLu().solve(residual);
    if (!step.allFinite()) break;
    estimate -= step;
  }
  *xy = estimate;
  return (distortNormalized(cam, estimate) - xy_distorted).norm() < 1e-12;
}

bool project(const CameraModel& cam, const Eigen::Vector3d& p_C, Eigen::Vector2d* uv) {
  if (!(p_C.z() > 1e-9)) return false;
  const Eigen::Vector2d xd = distortNormalized(cam, p_C.head<2>() / p_C.z());
  *uv = {cam.fx * xd.x() + cam.cx, cam.fy * xd.y() + cam.cy};
  return true;
}

bool project(const CameraModel& cam, const Eigen::Vector3d& p_C, Eigen::Vector2d* uv,
             Eigen::Matrix<double, 2, 3>* J_uv_p) {
  if (!(p_C.z() > 1e-9)) return false;
  const double inv_z = 1.0 / p_C.z();
  const Eigen::Vector2d xy = p_C.head<2>() * inv_z;
  const Eigen::Vector2d xd = distortNormalized(cam, xy);
  *uv = {cam.fx * xd.x() + cam.cx, cam.fy * xd.y() + cam.cy};
  if (J_uv_p != nullptr) {
    Eigen::Matrix<double, 2, 3> J_xy_p;
    J_xy_p << inv_z, 0.0, -xy.x() * inv_z, 0.0, inv_z, -xy.y() * inv_z;
    const Eigen::Matrix2d J_xd_xy = distortNormalizedJacobian(cam, xy);
    const Eigen::Matrix2d F = Eigen::Vector2d(cam.fx, cam.fy).asDiagonal();
    *J_uv_p = F * J_xd_xy * J_xy_p;
  }
  return true;
}

Eigen::Vector2d projectUndistorted(const CameraModel& cam, const Eigen::Vector3d& p_C) {
  return {cam.fx * p_C.x() / p_C.z() + cam.cx, cam.fy * p_C.y() / p_C.z() + cam.cy};
}

Eigen::Matrix<double, 2, 3> projectUndistortedJacobian(const CameraModel& cam,
                                                       const Eigen::Vector3d& p_C) {
  const double inv_z = 1.0 / p_C.z();
  Eigen::Matrix<double, 2, 3> J;
  J << cam.fx * inv_z, 0.0, -cam.fx * p_C.x() * inv_z * inv_z, 0.0, cam.fy * inv_z,
      -cam.fy * p_C.y() * inv_z * inv_z;
  return J;
}

Eigen::Matrix<double, 2, 9> projectIntrinsicsJacobian(const CameraModel& cam,
                                                      const Eigen::Vector3d& p_C) {
  const Eigen::Vector2d xy = p_C.head<2>() / p_C.z();
  const Eigen::Vector2d xd = distortNormalized(cam, xy);
  const double x = xy.x(), y = xy.y();
  const double r2 = x * x + y * y;
  Eigen::Matrix<double, 2, 9> J = Eigen::Matrix<double, 2, 9>::Zero();
  J(0, 0) = xd.x();
  J(1, 1) = xd.y();
  J(0, 2) = 1.0;
  J(1, 3) = 1.0;
  // d x_d / d(k1, k2, p1, p2, k3), scaled by fx / fy.
  const double dk[3] = {r2, r2 * r2, r2 * r2 * r2};
  J(0, 4) = cam.fx * x * dk[0];
  J(1, 4) = cam.fy * y * dk[0];
  J(0, 5) = cam.fx * x * dk[1];
  J(1, 5) = cam.fy * y * dk[1];
  J(0, 8) = cam.fx * x * dk[2];
  J(1, 8) = cam.fy * y * dk[2];
  J(0, 6) = cam.fx * 2.0 * x * y;
  J(1, 6) = cam.fy * (r2 + 2.0 * y * y);
  J(0, 7) = cam.fx * (r2 + 2.0 * x * x);
  J(1, 7) = cam.fy * 2.0 * x * y;
  return J;
}

Eigen::Vector3d unproject(const CameraModel& cam, const Eigen::Vector2d& uv) {
  const Eigen::Vector2d xd((uv.x() - cam.cx) / cam.fx, (uv.y() - cam.cy) / cam.fy);
  Eigen::Vector2d xy;
  undistortNormalized(cam, xd, &xy);
  return {xy.x(), xy.y(), 1.0};
}

Eigen::Vector2d undistortPixel(const CameraModel& cam, const Eigen::Vector2d& uv) {
  const Eigen::Vector3d ray = unproject(cam, uv);
  return {cam.fx * ray.x() + cam.cx, cam.fy * ray.y() + cam.cy};
}

CameraModel scaledCamera(const CameraModel& cam, double factor) {
  CameraModel out = cam;
  out.width = static_cast<int>(std::lround(cam.width * factor));
  out.height = static_cast<int>(std::lround(cam.height * factor));
  out.fx = cam.fx * factor;
  out.fy = cam.fy * factor;
  out.cx = (cam.cx + 0.5) * factor - 0.5;
  out.cy = (cam.cy + 0.5) * factor - 0.5;
  return out;
}

}  // namespace samfov
