#include "samfov/teleop/virtual_fixture.hpp"

#include <cmath>

namespace samfov::teleop {

FixtureTwist virtualFixture(const FixtureConfig& config, const Eigen::Vector3d& p_W_tip,
                            const Eigen::Matrix3d& R_W_E, const Eigen::Isometry3d& T_W_H) {
  FixtureTwist out;
  const Eigen::Vector3d z_H = T_W_H.linear().col(2);
  const Eigen::Vector3d d = p_W_tip - T_W_H.translation();
  out.height_m = d.dot(z_H);
  const Eigen::Vector3d lateral = d - out.height_m * z_H;
  out.lateral_offset_m = lateral.norm();
  // Inside the hole (negative height) the peg is guided by the walls; the fixture keeps pulling
  // so a tracked axis still centres it.
  if (!config.enabled || out.lateral_offset_m > config.capture_radius_m ||
      out.height_m > config.capture_height_m || !p_W_tip.allFinite() || !R_W_E.allFinite() ||
      !T_W_H.matrix().allFinite()) {
    return out;
  }
  out.active = true;
  Eigen::Vector3d v = -config.lateral_gain_1_s * lateral;
  if (v.norm() > config.max_speed_m_s) v *= config.max_speed_m_s / v.norm();
  out.v_W = v;
  // Turn the peg's axis z_E onto -z_H: rotation about z_E x (-z_H) by the angle between them.
  const Eigen::Vector3d z_E = R_W_E.col(2);
  const Eigen::Vector3d axis = z_E.cross(-z_H);
  const double s = axis.norm(), c = z_E.dot(-z_H);
  if (s > 1e-12) out.w_W = config.angular_gain_1_s * std::atan2(s, c) * axis / s;
  return out;
}

}  // namespace samfov::teleop
