#pragma once
/// @file
/// Hand-eye (camera on the flange) and eye-to-hand (camera on the platform, target on the end
/// effector) calibration from robot poses and views of a planar target.
///
/// Both cases share one model. With H the robot body (flange F or end effector E) and B the
/// robot base (the platform on SAM), every view i gives
///   eye-in-hand:  T_C_T,i = X^-1 T_B_H,i^-1 Y,  X = T_H_C (T_F_C), Y = T_B_T (target in the base)
///   eye-to-hand:  T_C_T,i = X^-1 T_B_H,i   Y,  X = T_B_C,          Y = T_H_T (target on the EE)
/// A closed form (cv::calibrateHandEye, the chosen method) starts the solve; a Ceres bundle
/// adjustment over every image's reprojection error (Huber loss) then refines X and Y jointly.
/// Refinement is started from every closed-form method and the lowest cost wins, so the result
/// does not depend on which closed form happened to work. No OpenCV in this header.

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "samfov/calibration/calibration_target.hpp"
#include "samfov/calibration/intrinsic_calibration.hpp"
#include "samfov/calibration/target_detector.hpp"
#include "samfov/core/types.hpp"
#include "samfov/perception/camera_model.hpp"

namespace samfov {

enum class HandEyeSetup { kEyeInHand, kEyeToHand };
enum class HandEyeMethod { kPark, kTsai, kHoraud, kAndreff, kDaniilidis };

/// "park", "tsai", ... ; parseHandEyeMethod throws samfov::Error naming `where` otherwise.
std::string handEyeMethodName(HandEyeMethod method);
HandEyeMethod parseHandEyeMethod(const std::string& name, const std::string& where);

/// One image with the robot pose at its exposure.
struct HandEyeView {
  std::string name;
  std::optional<TargetObservation> observation;  // empty: target not found
  Eigen::Isometry3d T_B_H = Eigen::Isometry3d::Identity();
};

struct HandEyeOptions {
  HandEyeSetup setup = HandEyeSetup::kEyeInHand;
  HandEyeMethod method = HandEyeMethod::kPark;
  bool refine = true;
  /// Also start the refinement from the other closed-form methods and keep the lowest cost.
  bool multi_start = true;
  double huber_px = 1.0;
  /// Noise model of the refinement. Image points: pixel_sigma_px. Robot poses: with both sigmas
  /// > 0 every view's pose gets a correction T_B_H Exp(dv) with this prior (errors in variables),
  /// so inconsistent robot poses are not forced onto X; with 0 the robot poses are exact and the
  /// refinement is a pure reprojection adjustment.
  double pixel_sigma_px = 0.5;
  double robot_rotation_sigma_deg = 0.1;
  double robot_translation_sigma_m = 0.001;
  /// Relative motions rotating less than this count as pure translations (degenerate).
  double min_rotation_deg = 5.0;
  /// Rotation axes closer than this count as the same axis.
  double min_axis_separation_deg = 15.0;
};

/// Spread of the per-view estimates of Y (Y_i from T_B_H,i, X and the view's own PnP pose).
struct HandEyeConsistency {
  double rotation_rms_deg = 0.0;
  double rotation_max_deg = 0.0;
  double translation_rms_m = 0.0;
  double translation_max_m = 0.0;
};

struct HandEyeViewResult {
  std::string name;
  std::string status;  // "ok", "no target", "too few points"
  bool used = false;
  double rms_px = 0.0;              // final X, Y
  double closed_form_rms_px = 0.0;  // closed form of the chosen method
  double pnp_rms_px = 0.0;          // the view's own PnP pose (a lower bound)
  std::vector<Eigen::Vector2d> uv;
  std::vector<Eigen::Vector2d> residual;  // detected - projected, px (final X, Y, nominal pose)
  /// Correction of this view's robot pose by the refinement (rotation rad, translation m).
  Vector6 robot_correction = Vector6::Zero();
};

/// Result of one closed-form method, with Y fitted to it and the reprojection RMS it gives.
struct ClosedFormResult {
  HandEyeMethod method = HandEyeMethod::kPark;
  bool ok = false;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d Y = Eigen::Isometry3d::Identity();
  double rms_px = 0.0;
  /// Refinement started from this method: converged pose and RMS (when refined).
  Eigen::Isometry3d X_refined = Eigen::Isometry3d::Identity();
  double refined_rms_px = 0.0;
};

struct HandEyeResult {
  HandEyeSetup setup = HandEyeSetup::kEyeInHand;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();  // T_F_C / T_B_C
  Eigen::Isometry3d Y = Eigen::Isometry3d::Identity();  // T_B_T / T_E_T
  double rms_px = 0.0;
  bool refined = false;
  HandEyeMethod method = HandEyeMethod::kPark;      // the requested closed form
  HandEyeMethod best_start = HandEyeMethod::kPark;  // start of the kept refinement
  std::vector<ClosedFormResult> closed_forms;
  /// 1-sigma of X and Y: rotation (rad, small rotation in the X resp. Y frame: X = X_hat Exp(d))
  /// then translation (m, in the parent frame), from the refinement covariance.
  Vector6 X_sigma = Vector6::Zero();
  Vector6 Y_sigma = Vector6::Zero();
  HandEyeConsistency consistency;
  std::vector<HandEyeViewResult> views;
  int used_views = 0;
  int distinct_rotation_axes = 0;
  std::vector<std::string> warnings;
};

/// Rotation (rad) and translation (m) of `a` relative to `b` in the perturbation convention of
/// X_sigma: a = b Exp(d_rot) with d_rot in b's frame, d_t = t_a - t_b.
Vector6 poseDifference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

/// Solves X and Y. Throws samfov::Error when fewer than 3 views hold the target, or every
/// relative motion is degenerate (no rotation, or all about one axis); the message counts them.
HandEyeResult calibrateHandEye(const CalibrationTarget& target, const CameraModel& camera,
                               const std::vector<HandEyeView>& views,
                               const HandEyeOptions& options = {}, const ProgressFn& progress = {});

}  // namespace samfov
