#pragma once
/// @file
/// Where a camera is in the world: the robot frame its calibration file names (`mount_frame`:
/// "platform" for cam0, "lwr_flange" for cam1) composed with the extrinsics T_mount_C,
///   T_W_C = T_W_mount(q) T_mount_C.
/// Written once for the tracker and the CLI (detect, render). Header-only: the model module's
/// kinematics is all it needs.

#include <string>

#include <Eigen/Geometry>

#include "samfov/core/error.hpp"
#include "samfov/core/types.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/robot_data.hpp"
#include "samfov/model/robot_model.hpp"
#include "samfov/perception/camera_model.hpp"

namespace samfov {

/// Index (into model.frames) of the frame `cam` is mounted on. Throws samfov::Error when the
/// camera's mount_frame is neither "platform" nor "lwr_flange", or the robot lacks that frame
/// (setup only, not for real-time code).
inline int cameraMountFrame(const RobotModel& model, const CameraModel& cam) {
  // The message is built only on failure: the tracker calls this for every frame.
  auto where = [&cam] { return cam.name.empty() ? "camera" : "camera '" + cam.name + "'"; };
  int frame = -1;
  if (cam.mount_frame == "platform") {
    frame = model.platform_frame;
  } else if (cam.mount_frame == "lwr_flange") {
    frame = model.flange_frame;
  } else if (cam.mount_frame.empty()) {
    throw Error(where(), "has no extrinsics (T_B_C or T_F_C): its pose on the robot is unknown");
  } else {
    throw Error(where(),
                "mount_frame: expected 'platform' or 'lwr_flange', got '" + cam.mount_frame + "'");
  }
  if (frame < 0) {
    throw Error(where(), "mount_frame '" + cam.mount_frame + "': the robot model '" +
                             model.source_file + "' has no such frame");
  }
  return frame;
}

/// T_W_C at q. Runs forwardKinematics(model, data, q); throws as cameraMountFrame.
inline Eigen::Isometry3d cameraPoseInWorld(const RobotModel& model, RobotData& data,
                                           const VectorN& q, const CameraModel& cam) {
  const int frame = cameraMountFrame(model, cam);
  forwardKinematics(model, data, q);
  return framePose(model, data, frame) * cam.T_mount_C;
}

}  // namespace samfov
