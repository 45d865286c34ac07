#pragma once
/// @file
/// Output of the calibration tools: the OpenCV FileStorage YAML of docs/architecture.md (Files:
/// camera file; the keys of perception's camera_io.hpp, so loadCameraCalibration reads it, then
/// the calibration's own) and the report folder (tables, PNGs). No OpenCV in this header.

#include <string>
#include <vector>

#include "samfov/calibration/hand_eye_calibration.hpp"
#include "samfov/calibration/intrinsic_calibration.hpp"

namespace samfov {

/// camera_name, image_width/height, camera_matrix, distortion_coefficients (no extrinsics; read
/// by loadCameraCalibration with T_mount_C = identity), then rms_px, opencv_rms_px, num_views_used,
/// calibration_flags, intrinsics_stddev (fx fy cx cy k1 k2 p1 p2 k3), per_view_images,
/// per_view_status, per_view_rms_px. Creates the file's folder; throws samfov::Error naming the
/// file.
void saveIntrinsicCalibration(const std::string& path, const IntrinsicResult& result,
                              const std::string& camera_name);

/// The intrinsics of `camera` with the extrinsics of `result`: T_F_C (eye-in-hand,
/// mount_frame lwr_flange) or T_B_C (eye-to-hand, platform), then rms_px, the other unknown
/// (T_B_T resp. T_E_T), X_sigma / Y_sigma (rotation rad, translation m), method, best_start,
/// consistency, per-view images, status and RMS. Creates the file's folder.
void saveHandEyeCalibration(const std::string& path, const CameraModel& camera,
                            const HandEyeResult& result);

/// Report folder (created): per_view_errors.csv and .md, report.md (intrinsics, standard
/// deviations, flags, warnings), coverage.png (points of every view over the image),
/// residuals.png (residual vectors, magnified), undistorted.png (the first used view, original
/// beside undistorted). Both plots draw the sensor 1:1 inside its border, with px axes and a
/// legend: one colour per view, red crosses for an outlier view ("flagged: <image> (rms X px)"),
/// red open circles for a detected view left out of the solve, and the arrows' scale.
void writeIntrinsicReport(const std::string& dir, const IntrinsicResult& result,
                          const CalibrationTarget& target);

/// Report folder: per_view_errors.csv and .md, report.md (X, Y, 3-sigma bounds, consistency,
/// closed forms, warnings, flagged views), coverage.png and residuals.png as above. A view is
/// flagged when its RMS exceeds 3 x the median view RMS (calibrateIntrinsics' default rule).
/// Without an image size in `camera` the plots assume 640 x 480 and say so.
void writeHandEyeReport(const std::string& dir, const HandEyeResult& result,
                        const CameraModel& camera);

/// A partial report when the solve failed: per_view_errors.csv/.md with the detection status of
/// each image, and report.md with the error. Never throws (best effort).
void writeFailureReport(const std::string& dir, const std::vector<std::string>& images,
                        const std::vector<std::string>& status, const std::string& error);

}  // namespace samfov
