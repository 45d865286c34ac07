#pragma once
/// @file
/// Pose of one AprilTag from its four corners. Tag frame = libapriltag's (model/scene.hpp):
/// origin at the centre, x right, y down as read, z into the tag; corners in det->p order at
/// (-s/2, s/2), (s/2, s/2), (s/2, -s/2), (-s/2, -s/2).

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "samfov/perception/apriltag_detector.hpp"
#include "samfov/perception/camera_model.hpp"

namespace samfov {

struct TagPose {
  bool valid = false;
  Eigen::Isometry3d T_C_tag = Eigen::Isometry3d::Identity();
  double reprojection_rms_px = 0.0;  // of the chosen solution
  /// RMS of the other planar (IPPE) solution; a ratio near 1 means the flip is ambiguous.
  double alternative_rms_px = 0.0;
};

/// IPPE_SQUARE (cv::solvePnP) on the undistorted corners; of its two solutions the one with the
/// smaller reprojection error (through the full distorted model) wins.
TagPose estimateTagPoseIppe(const CameraModel& cam, const std::array<Eigen::Vector2d, 4>& corners,
                            double tag_size_m);

/// libapriltag's estimate_tag_pose (homography + orthogonal iteration, its own ambiguity check)
/// as a peer. Needs a distortion-free camera (corners are used as given) and converts the
/// principal point to libapriltag's pixel convention.
TagPose estimateTagPoseApriltag(const CameraModel& cam, const TagDetection& detection,
                                double tag_size_m);

/// Reprojection RMS (px) of the tag corners at T_C_tag.
double tagReprojectionRms(const CameraModel& cam, const std::array<Eigen::Vector2d, 4>& corners,
                          double tag_size_m, const Eigen::Isometry3d& T_C_tag);

/// ViSP's tag frame is libapriltag's rotated by 180 deg about x: T_C_visp = T_C_tag * Rx(pi).
Eigen::Isometry3d vispTagFrameFromApriltag(const Eigen::Isometry3d& T_C_tag);

}  // namespace samfov
