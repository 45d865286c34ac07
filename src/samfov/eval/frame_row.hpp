#pragma once
/// @file
/// One evaluated camera frame: what perception found, the tracker's estimate, their errors
/// against the ground truth, which target features the arm hides, and (cam0) the FoV score of
/// the recorded yaw against the optimizer's best. NaN marks what a frame does not have.

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace samfov::eval {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// One tag detection of a frame.
struct TagRow {
  int id = -1;
  double margin = 0.0;  // libapriltag's decision margin
  std::array<Eigen::Vector2d, 4> corners;
};

/// One target feature (tag corner or centre, hole rim or centre) as the camera sees it at the
/// recorded joint state.
struct FeatureRow {
  std::string name;  // "tag3.c1", "hole.centre", ...
  bool in_frame = false;
  bool occluded = false;    // a Bullet ray test from the camera hits a shape first
  std::string occluded_by;  // "lwr_link_5", "tool", "box", ...
  Eigen::Vector2d pixel = Eigen::Vector2d::Constant(kNaN);
};

/// Per-stage wall time of a frame, ms.
struct StageMs {
  double decode = 0.0, detect = 0.0, box = 0.0, hole = 0.0, track = 0.0, occlusion = 0.0, fov = 0.0;
};

struct FrameRow {
  std::int64_t timestamp_ns = 0;
  std::string camera;  // "cam0", "cam1"
  int n_tags = 0;
  std::vector<int> tag_ids;
  std::vector<TagRow> tags;  // not read back from frames.csv (tags.csv has them)
  // The box: this frame's measurement and the tracker's estimate after it, in W.
  bool box_measured = false;
  Eigen::Isometry3d T_W_O_measured = Eigen::Isometry3d::Identity();
  bool box_tracked = false;
  Eigen::Isometry3d T_W_O = Eigen::Isometry3d::Identity();
  double box_error_m = kNaN, box_error_deg = kNaN, box_measured_error_m = kNaN;
  // The hole (mouth centre).
  std::string hole_status;  // the detector's: "found", "occluded", "not_found", ...
  bool hole_measured = false;
  Eigen::Vector3d p_W_H_measured = Eigen::Vector3d::Constant(kNaN);
  bool hole_tracked = false;
  Eigen::Vector3d p_W_H = Eigen::Vector3d::Constant(kNaN);
  double hole_error_m = kNaN, hole_measured_error_m = kNaN;
  // Visibility at the recorded joint state (targets: truth, else estimate, else scene file).
  std::string targets_from;            // "groundtruth", "estimate", "scene"
  std::vector<FeatureRow> features;    // not read back from frames.csv (features.csv has them)
  std::vector<std::string> occluders;  // the shapes that hide a feature in the frame
  int features_in_frame = 0;
  int features_occluded = 0;   // in the frame but hidden
  bool hole_occluded = false;  // the hole centre, in the frame, hidden
  // FoV (cam0): the recorded yaw's score and the optimizer's best from the recorded state.
  double yaw_deg = kNaN;
  double fov_score = kNaN;
  double fov_best_yaw_deg = kNaN;
  double fov_best_score = kNaN;
  bool better_yaw = false;  // the optimizer beats the recorded yaw by its hysteresis margin
  StageMs ms;
};

}  // namespace samfov::eval
