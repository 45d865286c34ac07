#pragma once
/// @file
/// Camera calibration files: OpenCV FileStorage YAML (readable by cv::FileStorage) and Kalibr's
/// camchain.yaml. Errors throw samfov::Error naming the file and the field.
///
/// FileStorage layout written and read here (docs/architecture.md, Files: camera file):
///   %YAML:1.0
///   ---
///   camera_name: cam0
///   image_width: 1280
///   image_height: 960
///   camera_matrix: !!opencv-matrix {rows: 3, cols: 3, dt: d, data: [...]}
///   distortion_coefficients: !!opencv-matrix {rows: 1, cols: 5, dt: d, data: [k1 k2 p1 p2 k3]}
///   T_B_C: !!opencv-matrix {rows: 4, cols: 4, dt: d, data: [...]}   # or T_F_C (flange)
///   mount_frame: platform                                           # optional

#include <map>
#include <string>
#include <vector>

#include "samfov/perception/camera_model.hpp"

namespace samfov {

/// Loads an OpenCV FileStorage YAML calibration. T_B_C sets mount_frame "platform", T_F_C sets
/// "lwr_flange"; a mount_frame key must agree with the extrinsic key. With neither (an
/// intrinsics-only file, as `samfov calib intrinsics` writes) mount_frame stays empty: commands
/// that place the camera on the robot then refuse it through requireExtrinsics().
CameraModel loadCameraCalibration(const std::string& path);

/// Throws samfov::Error naming `path` and the missing key unless `cam` has extrinsics (T_B_C or
/// T_F_C). `user` names what needs them, e.g. "samfov render". With a non-empty
/// `expected_mount` ("platform" or "lwr_flange"), the file must be mounted there.
void requireExtrinsics(const CameraModel& cam, const std::string& path, const std::string& user,
                       const std::string& expected_mount = "");

/// Extra scalar fields written after the standard ones (e.g. "rms_px", "num_views").
using CalibrationExtras = std::map<std::string, double>;

/// Saves in the format above. The extrinsic key is T_F_C when mount_frame is "lwr_flange",
/// T_B_C when "platform"; with an empty mount_frame the file has intrinsics only.
void saveCameraCalibration(const std::string& path, const CameraModel& cam,
                           const CalibrationExtras& extras = {});

/// One camera of a Kalibr camchain.yaml (camera_model pinhole, distortion_model radtan).
struct KalibrCamera {
  CameraModel camera;  // name = the camchain key (cam0, cam1, ...)
  bool has_T_cam_imu = false;
  Eigen::Isometry3d T_cam_imu = Eigen::Isometry3d::Identity();  // pose of the IMU in the camera
  bool has_T_cn_cnm1 = false;
  Eigen::Isometry3d T_cn_cnm1 = Eigen::Isometry3d::Identity();
};

/// Reads every camera of a Kalibr camchain.yaml. Kalibr's radtan is [k1 k2 p1 p2] (k3 = 0).
std::vector<KalibrCamera> loadKalibrCamchain(const std::string& path);

}  // namespace samfov
