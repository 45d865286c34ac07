#pragma once
/// @file
/// Weights and shape parameters of the view objective and the solver (models/fov/default.yaml
/// documents each key). Every cost term is a mean over its items, times its weight, so a weight
/// means the same for any number of tags or rim points.

#include <string>

namespace samfov::fov {

/// Directions the operator's joystick x and y axes move the tool tip in.
enum class JoystickFrame {
  kWorld,  // W's x and y (the default: the operator's frame on the ground)
  kBase,   // the platform's x and y (they turn with the yaw)
  /// cam0's x and -y: the stick's right and up are the image's right and up at the image
  /// centre, whatever the yaw (teleop's `camera` frame; the joystick terms are then ~0).
  kCamera,
};
/// Parses "world", "base" or "camera"; false for anything else.
bool parseJoystickFrame(const std::string& name, JoystickFrame* frame);
const char* toString(JoystickFrame frame);

struct FovWeights {
  double hidden = 10.0;              // fraction of features hidden (Bullet ray tests; not smooth)
  double clearance = 2.0;            // smooth hinge on each sight line's clearance from the arm
  double in_frame = 5.0;             // smooth hinge on each feature's margin to the image border
  double viewing_angle = 1.0;        // (1 - cos) of each tag's normal against its line of sight
  double image_size = 0.5;           // smooth hinge on the box's and the hole's image size
  double joystick_orthogonal = 1.0;  // cos of the angle between the two image directions
  double joystick_aligned = 1.0;     // x -> image right, y -> image up
  double joystick_handedness = 2.0;  // penalty on a mirrored mapping
  double joint_limits = 1.0;         // smooth hinge on each joint's distance to its limits
  double yaw_change = 0.05;          // (psi - psi_current)^2, per rad^2
};

struct FovConfig {
  FovWeights weights;
  int hole_rim_points = 16;
  /// A visible feature counts as seen in the `hidden` term only with this clearance from every
  /// capsule (m) and this margin to the image border (px).
  double visible_clearance_m = 0.01;
  double visible_margin_px = 10.0;
  /// Sight lines closer to a capsule than this (m) start to cost (clearance hinge).
  double clearance_safe_m = 0.05;
  /// Features closer to the image border than this (distorted px) start to cost.
  double in_frame_margin_px = 40.0;
  /// Image size below which the box's top-face diagonal / the hole's diameter costs (px).
  double box_size_ref_px = 300.0;
  double hole_size_ref_px = 40.0;
  /// A joint closer to its limit than this (rad) costs; the predictor's hard margin is below.
  double joint_margin_safe_rad = 0.349065850398866;  // 20 deg
  /// The predicted configuration must stay this far inside the URDF limits (rad), else the yaw
  /// is infeasible.
  double joint_limit_margin_rad = 0.05;  // 2.865 deg
  /// Width of the smooth hinge's quadratic zone, in units of its normalised argument.
  double hinge_smoothing = 0.2;
  JoystickFrame joystick_frame = JoystickFrame::kWorld;

  /// Solver: coarse grid over the feasible yaw range, then Ceres on the best candidates.
  int grid_samples = 72;
  int refine_candidates = 2;
  /// Around each candidate, the objective is scanned at this step (rad) over the neighbouring
  /// grid cells before Ceres polishes the best scan sample: the `hidden` term is a step
  /// function that the smooth residuals cannot see.
  double fine_step_rad = 0.00872664625997165;  // 0.5 deg
  int refine_max_iterations = 5;
  /// Yaw range searched (rad), intersected with the base joint limits.
  double yaw_min_rad = -3.14159265358979;
  double yaw_max_rad = 3.14159265358979;
  /// Arm predictor continuation step (rad of yaw).
  double predictor_step_rad = 0.183259571459405;  // 10.5 deg: one RK4 step per grid cell
  /// A new optimum must beat the incumbent yaw's score by this much before the yaw moves.
  double hysteresis = 0.6;
};

/// Loads a FoV config file (models/fov/default.yaml); unknown keys, wrong types and
/// out-of-range values throw samfov::Error naming the file and the field.
FovConfig loadFovConfig(const std::string& path);
/// models/fov/default.yaml of this source tree.
std::string defaultFovConfigPath();

}  // namespace samfov::fov
