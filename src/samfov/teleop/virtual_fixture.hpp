#pragma once
/// @file
/// Assistance near the hole: within capture_radius_m of the tracked hole's axis and
/// capture_height_m above its mouth, a twist that pulls the tool's axis onto the hole's axis
/// (lateral P-pull, clamped to max_speed_m_s, and a rotation that turns the peg's z onto -z_H).
/// It adds to the operator's twist, so the operator can still leave, and acts only on a tracked
/// hole: the robot's belief, never the truth. Real-time safe.

#include <Eigen/Geometry>

#include "samfov/teleop/teleop_config.hpp"

namespace samfov::teleop {

struct FixtureTwist {
  bool active = false;
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_W = Eigen::Vector3d::Zero();
  double lateral_offset_m = 0.0;  // of the tip from the hole's axis
  double height_m = 0.0;          // of the tip above the mouth, along z_H
};

/// p_W_tip: the believed tool tip (its offset from the axis is what the pull removes, so the
/// impedance's steady-state error is pulled out too); R_W_E: the reference's rotation (peg
/// along its z); T_W_H: the tracked hole (z_H out of the box, the mouth at the origin).
FixtureTwist virtualFixture(const FixtureConfig& config, const Eigen::Vector3d& p_W_tip,
                            const Eigen::Matrix3d& R_W_E, const Eigen::Isometry3d& T_W_H);

}  // namespace samfov::teleop
