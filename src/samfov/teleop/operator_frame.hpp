#pragma once
/// @file
/// The frame the operator's axes are commanded in, and where those axes point in cam0's image.
///
///   world   stick x, y, z = W's x, y, z (the operator on the ground; fixed as the base turns)
///   base    the platform's x, y, z (turns with the yaw)
///   camera  cam0's x, -y, -z: stick right moves the tool right in the image, stick up moves it
///           up, the right trigger moves it towards the camera, whatever the yaw (the paper's
///           problem (c))
///
/// Rotations use the same axes (right stick x about the frame's z, y about its x).

#include <Eigen/Geometry>

#include "samfov/perception/camera_model.hpp"
#include "samfov/teleop/teleop_config.hpp"

namespace samfov::teleop {

/// R_W_F: the operator frame's axes in W (columns: stick right, stick up, trigger +).
/// R_W_P: the platform's rotation; T_W_C: cam0's (believed) pose.
Eigen::Matrix3d operatorAxesInWorld(JoystickFrame frame, const Eigen::Matrix3d& R_W_P,
                                    const Eigen::Isometry3d& T_W_C);

/// Where the stick's right and up move the tool tip p_W in cam0's distorted image.
struct StickImageDirections {
  bool valid = false;  // the tip is in front of the camera and projects
  Eigen::Vector2d right_px_per_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d up_px_per_m = Eigen::Vector2d::Zero();
  double angle_deg = 0.0;  // between the two (90 is ideal)
  /// right then up turn the wrong way in the image (u right, v down: a proper mapping has
  /// right x up < 0).
  bool mirrored = false;
  /// Angle of the stick's up from the image's up (0 ideal), deg, signed.
  double up_error_deg = 0.0;
};
StickImageDirections stickImageDirections(const CameraModel& cam0, const Eigen::Isometry3d& T_W_C,
                                          const Eigen::Vector3d& p_W, const Eigen::Matrix3d& R_W_F);

}  // namespace samfov::teleop
