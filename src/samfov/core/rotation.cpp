#include "samfov/core/rotation.hpp"

#include <algorithm>
#include <cmath>

#include "samfov/core/spatial.hpp"

namespace samfov {

Eigen::Quaterniond alignedQuaternion(const Eigen::Quaterniond& q,
                                     const Eigen::Quaterniond& reference) {
  if (reference.dot(q) < 0.0) return Eigen::Quaterniond(-q.w(), -q.x(), -q.y(), -q.z());
  return q;
}

Eigen::Quaterniond orientationError(const Eigen::Quaterniond& q_desired,
                                    const Eigen::Quaterniond& q_current) {
  const Eigen::Quaterniond q = alignedQuaternion(q_current, q_desired);
  Eigen::Quaterniond e = q_desired.conjugate() * q;
  if (e.w() < 0.0) e.coeffs() = -e.coeffs();
  return e;
}

double rotationAngle(const Eigen::Matrix3d& R) {
  const double c = std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0);
  // acos is ill-conditioned near 0; use the skew part for small angles.
  const Eigen::Vector3d s(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  return std::atan2(0.5 * s.norm(), c);
}

Eigen::Matrix3d rotationFromRpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d rpyFromRotation(const Eigen::Matrix3d& R) {
  const double pitch = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}

Eigen::Matrix3d rotationFromThetaU(const Eigen::Vector3d& theta_u) {
  const double angle = theta_u.norm();
  if (angle < 1e-15) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, theta_u / angle).toRotationMatrix();
}

Eigen::Vector3d thetaUFromRotation(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Matrix6 adjointLinearFirst(const Eigen::Isometry3d& T_a_b) {
  Matrix6 ad = Matrix6::Zero();
  const Eigen::Matrix3d R = T_a_b.linear();
  ad.topLeftCorner<3, 3>() = R;
  ad.topRightCorner<3, 3>() = skew(T_a_b.translation()) * R;
  ad.bottomRightCorner<3, 3>() = R;
  return ad;
}

Eigen::Isometry3d makePose(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = p;
  return T;
}

}  // namespace samfov
