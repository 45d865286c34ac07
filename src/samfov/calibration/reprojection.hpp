#pragma once
/// @file
/// Internal to the calibration module (not installed, not included by public headers):
/// templated radtan projection and pose helpers shared by the Ceres cost functions.

#include <ceres/rotation.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "samfov/perception/radtan_distortion.hpp"

namespace samfov::calib_detail {

/// Intrinsics block layout: fx fy cx cy k1 k2 p1 p2 k3 (as projectIntrinsicsJacobian).
inline constexpr int kIntrinsicsSize = 9;
/// Pose block layout: angle-axis (3) then translation (3); p_out = R p_in + t.
inline constexpr int kPoseSize = 6;

/// OpenCV's radtan projection (perception/radtan_distortion.hpp) of p_C with intrinsics k.
template <typename T>
void projectRadtan(const T* k, const T* p_C, T* uv) {
  const T x = p_C[0] / p_C[2];
  const T y = p_C[1] / p_C[2];
  T xd, yd;
  distortRadtan(k + 4, x, y, &xd, &yd);
  uv[0] = k[0] * xd + k[2];
  uv[1] = k[1] * yd + k[3];
}

/// p_out = R(pose[0..2]) p_in + pose[3..5].
template <typename T>
void transformPoint(const T* pose, const T* p_in, T* p_out) {
  ceres::AngleAxisRotatePoint(pose, p_in, p_out);
  p_out[0] += pose[3];
  p_out[1] += pose[4];
  p_out[2] += pose[5];
}

/// p_out = R^T (p_in - t), the inverse of transformPoint.
template <typename T>
void inverseTransformPoint(const T* pose, const T* p_in, T* p_out) {
  const T minus_aa[3] = {-pose[0], -pose[1], -pose[2]};
  const T d[3] = {p_in[0] - pose[3], p_in[1] - pose[4], p_in[2] - pose[5]};
  ceres::AngleAxisRotatePoint(minus_aa, d, p_out);
}

inline Eigen::Matrix<double, 6, 1> poseToVector(const Eigen::Isometry3d& T) {
  Eigen::Matrix<double, 6, 1> v;
  const Eigen::AngleAxisd aa(T.rotation());
  v.head<3>() = aa.angle() * aa.axis();
  v.tail<3>() = T.translation();
  return v;
}

inline Eigen::Isometry3d vectorToPose(const double* v) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d aa(v[0], v[1], v[2]);
  const double angle = aa.norm();
  if (angle > 0.0) T.linear() = Eigen::AngleAxisd(angle, aa / angle).toRotationMatrix();
  T.translation() = Eigen::Vector3d(v[3], v[4], v[5]);
  return T;
}

}  // namespace samfov::calib_detail
