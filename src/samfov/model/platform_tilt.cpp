#include "samfov/model/platform_tilt.hpp"

namespace samfov {

Eigen::Isometry3d platformTiltTransform(double roll, double pitch,
                                        const Eigen::Vector3d& p_W_S) noexcept {
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()))
                                .toRotationMatrix();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = p_W_S - R * p_W_S;
  return T;
}

}  // namespace samfov
