#pragma once
/// @file
/// The view objective: how good cam0's view of the targets is with the base at yaw psi and the
/// arm in its predicted configuration q(psi). A cost in separate terms (FovWeights), each >= 0;
/// the score is -sum(terms), higher is better, 0 the best possible.
///
/// Every term but `hidden` is a sum of squared residuals r_k (Ceres refines on them):
///   clearance   r = sqrt(w/N) h(1 - c_f / c_safe), c_f = sight-line clearance from the nearest
///               capsule (negative inside it, so hidden features get a gradient out of it too);
///   in_frame    r = sqrt(w/N) h(1 - m_f / m_safe), m_f = distorted-pixel margin to the border;
///   viewing_angle r = sqrt(w/T) (1 - cos), tag normal against the line of sight;
///   image_size  r = sqrt(w/2) h(1 - s / s_ref), box top-face diagonal and hole diameter (px);
///   joystick    the image directions a, b of the joystick's x and y axes (image Jacobian of the
///               tool tip), unit: r = sqrt(w_o) a.b, sqrt(w_a/2) (a - right), sqrt(w_a/2) (b - up)
///               (2 components each: cost w_a (2 - cos_x - cos_y)), sqrt(w_h) h(a x b) (a
///               mirrored mapping has a x b > 0 in (u right, v down));
///   joint_limits r = sqrt(w/8) h(1 - m_i / m_safe);   yaw_change r = sqrt(w) (psi - psi_0);
/// with the C1 hinge h(x) = 0 (x <= 0), x^2 / 2d (x < d), x - d/2. `hidden` = w * the mean,
/// over the known targets, of the fraction lost: tags not wholly visible (one hidden corner
/// and the detector loses the tag), hole features not visible (a feature is not visible when a
/// Bullet ray test hits a shape, or it is out of the image or behind the camera). It is a step
/// function and is left out of the residuals. A feature counts as seen there only with
/// FovConfig::visible_clearance_m and visible_margin_px to spare.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "samfov/core/types.hpp"
#include "samfov/fov/fov_config.hpp"
#include "samfov/fov/occlusion_oracle.hpp"
#include "samfov/fov/view_targets.hpp"
#include "samfov/model/robot_data.hpp"
#include "samfov/model/robot_model.hpp"
#include "samfov/perception/camera_model.hpp"

namespace samfov::fov {

struct ViewTerms {
  double hidden = 0.0;
  double clearance = 0.0;
  double in_frame = 0.0;
  double viewing_angle = 0.0;
  double image_size = 0.0;
  double joystick_orthogonal = 0.0;
  double joystick_aligned = 0.0;
  double joystick_handedness = 0.0;
  double joint_limits = 0.0;
  double yaw_change = 0.0;
  double total() const;
};

/// One feature as cam0 sees it at one configuration.
struct FeatureView {
  bool in_front = false;      // in front of the camera
  bool in_frame = false;      // inside the image (distorted pixels)
  bool front_facing = false;  // the surface it lies on faces the camera
  bool occluded = false;      // a Bullet ray test hit a shape
  bool visible = false;       // in_frame && !occluded
  int occluder = -1;          // OcclusionOracle shape index
  std::string occluded_by;    // its name ("lwr_link_5", "tool", "box", ...), empty if none
  double clearance_m = 0.0;   // of the sight line from the nearest capsule
  double margin_px = 0.0;     // to the image border (negative outside)
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // distorted (valid when in_front)
};

/// The joystick's x and y axes as image directions (px per m of tool motion).
struct JoystickView {
  bool valid = false;  // the tool tip is in front of the camera
  Eigen::Vector2d x_px_per_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d y_px_per_m = Eigen::Vector2d::Zero();
  double angle_deg = 0.0;  // between the two image directions (90 is ideal)
  bool mirrored = false;   // x then y turn the wrong way (a left-handed image mapping)
};

struct ViewEvaluation {
  double psi = 0.0;
  ViewTerms terms;
  double score = 0.0;                 // -terms.total()
  std::vector<FeatureView> features;  // same order as ViewObjective::features()
  JoystickView joystick;
  int visible_count = 0;
  int hidden_count = 0;
};

class ViewObjective {
 public:
  /// `camera` is cam0 (mount_frame "platform" or "lwr_flange"; its T_mount_C is used).
  ViewObjective(const RobotModel& model, const CameraModel& camera, const FovConfig& config);

  /// Builds the features of the targets and places the target box in the occlusion world.
  void setTargets(const ViewTargets& targets);
  const std::vector<ViewFeature>& features() const { return features_; }
  const ViewTargets& targets() const { return targets_; }

  /// Full evaluation at a (predicted) configuration q. psi_reference is the yaw the yaw_change
  /// term measures from. `exact`: a Bullet ray test for every feature in the image (the first
  /// shape hit is named); otherwise OcclusionOracle::firstHitCulled (same visibility, cheaper:
  /// the search uses it).
  /// `robust` = false scores every visible feature as seen (no visible_clearance_m /
  /// visible_margin_px): the solver scores the incumbent yaw so, which makes the hysteresis a
  /// Schmitt trigger on each feature (a feature must clear the margin to win a new yaw, but
  /// keeps the current one until it is really lost).
  void evaluate(const VectorN& q, double psi_reference, ViewEvaluation* out, bool exact = true,
                bool robust = true);
  /// The smooth residuals only (no ray tests), in a fixed layout of residualCount() entries.
  void residuals(const VectorN& q, double psi_reference, double* r);
  int residualCount() const;

  const OcclusionOracle& oracle() const { return oracle_; }
  const CameraModel& camera() const { return camera_; }
  const FovConfig& config() const { return config_; }
  const RobotModel& model() const { return model_; }
  /// Evaluations since construction (full and residual-only).
  long evaluationCount() const { return evaluations_; }

 private:
  void compute(const VectorN& q, double psi_reference, ViewEvaluation* out, double* r, bool exact,
               bool robust_scoring = true);
  /// Distorted projection, with the radius clamped where the lens polynomial stops being
  /// monotone (far outside the image); the excess is subtracted from the margin.
  bool projectGuarded(const Eigen::Vector3d& p_C, Eigen::Vector2d* uv, double* margin_px) const;
  double hinge(double x) const;

  const RobotModel& model_;
  CameraModel camera_;
  FovConfig config_;
  RobotData data_;
  OcclusionOracle oracle_;
  int mount_frame_ = -1;
  ViewTargets targets_;
  std::vector<ViewFeature> features_;
  int tag_count_ = 0;
  double valid_radius_ = 0.0;  // normalised radius up to which the distortion is trusted
  long evaluations_ = 0;
  std::vector<double> scratch_;  // residuals of a full evaluation
};

}  // namespace samfov::fov
