#pragma once
/// @file
/// The recorded-dataset layout (ASL/EuRoC, datasets/README.md) as data: camera sensors, frames,
/// joint samples, ground truth, and the column names the writer writes and the reader accepts.
///
///   DIR/cam0/data.csv         #timestamp [ns],filename         (cam1 the same)
///   DIR/cam0/data/<ns>.png    8-bit grey, the image exposed at mid-exposure time <ns>
///   DIR/cam0/sensor.yaml      EuRoC's camera sensor file (sensor_yaml.hpp)
///   DIR/joints/data.csv       #timestamp [ns],q0 [rad]..q7 [rad],qd0 [rad/s]..qd7 [rad/s]
///   DIR/groundtruth/data.csv  #timestamp [ns],box_x [m]..box_qz,hole_x [m]..hole_qz
///
/// Timestamps are integer nanoseconds of mid-exposure (images) or of the sample (joints, truth).

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>

#include <Eigen/Geometry>

#include "samfov/core/types.hpp"
#include "samfov/perception/camera_model.hpp"

namespace samfov::dataset {

/// Nanoseconds that samfov's recorders add to the simulated time 0. Kalibr's bag creator takes
/// an image's stamp from its file name, seconds = all but the last 9 digits, and sorts the names
/// as strings: every name must have more than 9 digits, all the same number. From this epoch
/// (2001-09-09 01:46:40 UTC, 19 digits, like EuRoC's) a recording keeps 19 digits for 286 years.
inline constexpr std::int64_t kRecordingEpochNs = 1000000000000000000LL;

/// A camera of the dataset as its sensor.yaml describes it.
struct CameraSensor {
  /// Intrinsics, distortion (k1 k2 p1 p2, k3 from samfov's extra key), resolution, the name
  /// (the folder, e.g. "cam0"), T_mount_C = EuRoC's T_BS (the camera in its mounting body) and
  /// mount_frame (samfov's extra key; empty when the file has none).
  CameraModel camera;
  double rate_hz = 0.0;
  std::string comment;
  /// samfov's simulated recordings: the true extrinsics (T_BS is the calibration the robot's
  /// perception used, which a calibration error makes differ from the truth).
  std::optional<Eigen::Isometry3d> T_BS_true;
};

/// One row of <cam>/data.csv.
struct Frame {
  std::int64_t timestamp_ns = 0;  // mid-exposure
  std::string filename;           // as in data.csv, relative to <cam>/data/
  std::string path;               // <dir>/<cam>/data/<filename>
  int line = 0;                   // 1-based line in data.csv
};

/// One row of joints/data.csv. Columns the file lacks are NaN.
struct JointSample {
  std::int64_t timestamp_ns = 0;
  VectorN q = VectorN::Zero();   // measured joint angles, rad
  VectorN qd = VectorN::Zero();  // measured joint rates, rad/s (NaN without qd columns)
  /// samfov's extra columns: the platform IMU's measured roll and pitch, rad (NaN: none).
  double imu_roll = std::numeric_limits<double>::quiet_NaN();
  double imu_pitch = std::numeric_limits<double>::quiet_NaN();
};

/// One row of groundtruth/data.csv: the true poses in W.
struct GroundTruthSample {
  std::int64_t timestamp_ns = 0;
  Eigen::Isometry3d T_W_O = Eigen::Isometry3d::Identity();  // box
  Eigen::Isometry3d T_W_H = Eigen::Isometry3d::Identity();  // hole
  /// samfov's extra columns: the true optical-frame pose of each camera ("cam0" -> T_W_C0),
  /// for the cameras the file has columns and values for.
  std::map<std::string, Eigen::Isometry3d> T_W_C;
  /// samfov's extra columns: the true platform tilt, rad (NaN: none).
  double platform_roll = std::numeric_limits<double>::quiet_NaN();
  double platform_pitch = std::numeric_limits<double>::quiet_NaN();
};

/// Column names (the reader also accepts the joint columns without their unit, `q0`).
inline constexpr const char* kTimestampColumn = "timestamp [ns]";
inline constexpr const char* kFilenameColumn = "filename";
std::string jointAngleColumn(int joint);  // "q3 [rad]"
std::string jointRateColumn(int joint);   // "qd3 [rad/s]"
/// The 7 pose columns of `prefix` ("box", "hole", "cam0"): x y z [m], qw qx qy qz.
std::array<std::string, 7> poseColumns(const std::string& prefix);
/// The shortest of %.15g, %.16g, %.17g that reads back as exactly `v` ("0" for +-0).
std::string shortestText(double v);

}  // namespace samfov::dataset
