#pragma once
/// @file
/// Intrinsic calibration (pinhole + OpenCV radtan) from views of a planar target:
/// cv::calibrateCamera for the start, then an optional Ceres bundle adjustment over the
/// intrinsics and every view's pose with a robust (Huber) loss. No OpenCV in this header.

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "samfov/calibration/calibration_target.hpp"
#include "samfov/calibration/target_detector.hpp"
#include "samfov/perception/camera_model.hpp"

namespace samfov {

/// Receives one human-readable progress line per step.
using ProgressFn = std::function<void(const std::string&)>;

/// One image of a calibration run; `observation` is empty when the target was not found.
struct CalibrationView {
  std::string name;  // the image file
  std::optional<TargetObservation> observation;
};

struct IntrinsicOptions {
  bool fix_aspect = false;  // fx / fy = 1 (CALIB_FIX_ASPECT_RATIO)
  bool fix_k3 = false;      // k3 = 0 (CALIB_FIX_K3)
  /// Ceres refinement with a Huber loss after cv::calibrateCamera (off: OpenCV's solution).
  bool refine = false;
  double huber_px = 1.0;  // robust loss scale of the refinement
  /// Views whose RMS exceeds this are dropped and the solve repeated (<= 0: keep every view).
  double max_view_rms_px = 0.0;
  /// A view is reported as an outlier when its RMS exceeds this multiple of the median view RMS.
  double outlier_factor = 3.0;
  int min_views = 3;
  int min_points_per_view = 6;
};

struct IntrinsicViewResult {
  std::string name;
  /// "ok", "no target", "too few points", "dropped" (RMS over the threshold), "outlier" (kept).
  std::string status;
  bool used = false;
  int point_count = 0;
  double rms_px = 0.0;
  std::vector<Eigen::Vector2d> uv;        // detected points
  std::vector<Eigen::Vector2d> residual;  // detected - projected, px
  Eigen::Isometry3d T_C_T = Eigen::Isometry3d::Identity();
};

struct IntrinsicResult {
  CameraModel camera;          // intrinsics and distortion; T_mount_C left identity
  double rms_px = 0.0;         // over every point of the used views, final parameters
  double opencv_rms_px = 0.0;  // cv::calibrateCamera's own RMS on the same views
  /// 1-sigma standard deviations of fx fy cx cy k1 k2 p1 p2 k3 (0 for fixed parameters), from
  /// the Jacobian at the solution, scaled by the residual variance.
  std::array<double, 9> stddev{};
  std::vector<IntrinsicViewResult> views;
  std::string flags;  // e.g. "CALIB_FIX_ASPECT_RATIO|CALIB_FIX_K3|ceres_huber_1px"
  bool refined = false;
  int used_views = 0;
  std::vector<std::string> warnings;
};

/// Calibrates from the given views. Throws samfov::Error when the views disagree in size, the
/// model is unknown, or fewer than min_views usable views remain (the message says how many were
/// found, without target, and dropped).
IntrinsicResult calibrateIntrinsics(const CalibrationTarget& target,
                                    const std::vector<CalibrationView>& views,
                                    const IntrinsicOptions& options = {},
                                    const ProgressFn& progress = {});

/// Detects the target in every image file (progress line per image); unreadable files throw.
std::vector<CalibrationView> detectViews(const CalibrationTarget& target,
                                         const std::vector<std::string>& image_files,
                                         const TargetDetectorOptions& options = {},
                                         const ProgressFn& progress = {});

}  // namespace samfov
