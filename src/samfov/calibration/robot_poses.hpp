#pragma once
/// @file
/// Robot poses for hand-eye calibration: from a CSV of poses, or by forward kinematics of the
/// joint states of a recorded dataset (docs/architecture.md, Files: dataset folder).

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "samfov/calibration/hand_eye_calibration.hpp"
#include "samfov/model/robot_model.hpp"

namespace samfov {

/// One image and the pose T_B_H of the body that carries the camera (hand-eye: the flange) or
/// the target (eye-to-hand: the end effector) at its exposure.
struct PosedImage {
  std::string image;  // file path
  Eigen::Isometry3d T_B_H = Eigen::Isometry3d::Identity();
};

/// Reads `image,tx,ty,tz,qx,qy,qz,qw` (metres, unit quaternion; a leading '#' on the header is
/// allowed). Throws samfov::Error naming the file, line and column for a missing column, a
/// non-number, or a quaternion whose norm is not 1 within 1e-3 (it is then normalised).
std::vector<PosedImage> readPosesCsv(const std::string& path);

/// Pairs image files with poses by file name (the CSV's `image` may be a bare name or a path).
/// Throws when the counts differ, or an image has no pose, naming both counts.
std::vector<PosedImage> matchPosesToImages(const std::vector<PosedImage>& poses,
                                           const std::vector<std::string>& image_files,
                                           const std::string& poses_file);

/// Poses from a dataset folder: `<camera>/data.csv` (`#timestamp [ns],filename`, images in
/// `<camera>/data/`) and `joints/data.csv` (`#timestamp [ns]`, q0..q7, qd0..qd7), read by
/// samfov::dataset::loadDataset (a row it would skip is an error here). The joint
/// angles are interpolated linearly at each image timestamp; FK of `model` gives T_W_F
/// (eye-in-hand; the world is the fixed base) or T_B_E = T_W_B^-1 T_W_E (eye-to-hand, B the
/// platform, which turns with the yaw). Images outside the joint time range throw.
std::vector<PosedImage> posesFromDataset(const std::string& dataset_dir, const std::string& camera,
                                         HandEyeSetup setup, const RobotModel& model);

}  // namespace samfov
