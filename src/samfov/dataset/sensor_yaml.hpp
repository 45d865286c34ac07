#pragma once
/// @file
/// A camera's sensor.yaml as EuRoC writes it, plus samfov's extra keys (which ASL readers
/// ignore):
///
///   # General sensor definitions.
///   sensor_type: camera
///   comment: cam0 (platform), samfov recording
///   # Sensor extrinsics wrt. the body-frame.
///   T_BS:
///     cols: 4
///     rows: 4
///     data: [r00, r01, r02, tx, r10, r11, r12, ty, r20, r21, r22, tz, 0.0, 0.0, 0.0, 1.0]
///   # Camera specific definitions.
///   rate_hz: 30
///   resolution: [1280, 960]
///   camera_model: pinhole
///   intrinsics: [fu, fv, cu, cv] #fu, fv, cu, cv
///   distortion_model: radial-tangential
///   distortion_coefficients: [k1, k2, p1, p2]
///   # samfov (ignored by ASL readers).
///   camera_name: cam0
///   mount_frame: platform      # the body of T_BS: platform (B) or lwr_flange (F)
///   distortion_k3: 0.0         # OpenCV's k3, when the lens has one
///   T_BS_true: {cols: 4, rows: 4, data: [...]}   # simulated recordings: the true extrinsics
///
/// T_BS is the camera's pose in its mounting body (p_B = T_BS p_S), samfov's T_mount_C.

#include <string>

#include "samfov/dataset/dataset_types.hpp"

namespace samfov::dataset {

/// The text of sensor.yaml for `sensor` (T_BS_true only when set, distortion_k3 only when
/// nonzero).
std::string sensorYamlText(const CameraSensor& sensor);

/// Writes sensorYamlText to `path`; throws samfov::Error naming the file when it cannot.
void writeSensorYaml(const std::string& path, const CameraSensor& sensor);

/// Reads a camera sensor.yaml (EuRoC's keys; unknown keys are allowed, other writers add their
/// own). The camera's name is `camera_name` or else `name_fallback` (the folder). Throws
/// samfov::Error naming the file and the key when sensor_type is not camera, camera_model not
/// pinhole, distortion_model not radial-tangential (or radtan), a required key (T_BS,
/// resolution, intrinsics, distortion_coefficients) is missing or has the wrong count, or
/// T_BS is not a rigid transform.
CameraSensor readSensorYaml(const std::string& path, const std::string& name_fallback);

}  // namespace samfov::dataset
