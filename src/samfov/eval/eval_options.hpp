#pragma once
/// @file
/// What `samfov eval` does with each recorded frame, and with what.

#include <cstdint>

#include <Eigen/Core>

#include "samfov/dataset/joint_interpolation.hpp"

namespace samfov::eval {

struct EvalOptions {
  /// Joint samples around an image's timestamp must be this close (TargetTracker's limit).
  std::int64_t max_joint_gap_ns = dataset::kDefaultMaxJointGapNs;
  /// The FoV optimizer's best yaw on every fov_every-th cam0 frame (0: never).
  int fov_every = 1;
  /// libapriltag's quad_decimate, as in the closed loop.
  double detector_decimate = 2.0;
  /// The platform tilt of the joints file's IMU columns turns about this suspension point
  /// (ControllerGains' platform.p_W_S), as the closed loop does.
  Eigen::Vector3d p_W_S = Eigen::Vector3d(0.0, 0.0, 2.6);
  bool use_imu = true;
  /// Images decoded ahead of the evaluation by a second thread (0: decode in line).
  int decode_ahead = 6;
};

}  // namespace samfov::eval
