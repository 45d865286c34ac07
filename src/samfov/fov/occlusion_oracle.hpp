#pragma once
/// @file
/// Which shape, if any, hides a point from the camera: a Bullet collision world (btCollisionWorld,
/// collision only; not the simulator) of the arm's link capsules, the peg, the platform and the
/// target box, posed by forward kinematics of a (predicted) configuration. Ray tests from the
/// camera centre decide visibility; the analytic clearance of each sight line from each capsule
/// gives the objective a gradient. No Bullet header leaks out of this file (pimpl).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "samfov/core/types.hpp"
#include "samfov/model/robot_model.hpp"

namespace samfov::fov {

struct OcclusionOptions {
  /// The platform's deck as a box in B (cam0 is mounted under it, at its rim, 5 cm below the
  /// platform origin, so the default deck, above the mount, hides only what lies above cam0).
  Eigen::Vector3d platform_size_m{0.8, 0.8, 0.1};
  Eigen::Vector3d platform_center_B{0.0, 0.0, 0.05};
  /// Sight lines end this short of the feature, so the surface a feature lies on never hides it.
  double feature_standoff_m = 0.002;
};

/// The first shape a sight line hits.
struct RayHit {
  int shape = -1;  // index into shapeName(), -1: nothing
  double fraction = 1.0;
};

class OcclusionOracle {
 public:
  /// One capsule per model capsule (URDF cylinders read as capsules; the peg is the "tool"
  /// link's), and the platform deck.
  OcclusionOracle(const RobotModel& model, const OcclusionOptions& options = {});
  ~OcclusionOracle();
  OcclusionOracle(const OcclusionOracle&) = delete;
  OcclusionOracle& operator=(const OcclusionOracle&) = delete;

  /// The target box (frame O at its top-face centre, z up), or none. Features on the faces
  /// turned away from the camera are then hidden by the box itself.
  void setTargetBox(const std::optional<Eigen::Isometry3d>& T_W_O, const Eigen::Vector3d& size_m);

  /// Poses every robot shape by forward kinematics at q.
  void setConfiguration(const VectorN& q);

  /// Bullet ray test from the camera centre to a feature (shortened by feature_standoff_m).
  RayHit firstHit(const Eigen::Vector3d& p_W_camera, const Eigen::Vector3d& p_W_feature) const;

  /// Whether a shape hides the feature, with the Bullet ray test only where the analytic
  /// clearance cannot tell: a sight line more than kCullMarginM clear of every capsule, on a
  /// surface facing the camera (the convex box cannot hide it), whose bounding box misses the
  /// platform's, is visible; one more than kCullMarginM inside a capsule is hidden (the shape
  /// reported is then that capsule, not necessarily the first hit). Everything else, grazing
  /// lines included, goes to Bullet. Visibility equals firstHit()'s (tests/unit/fov/
  /// test_geometry.cpp checks it on random lines); the solver's search uses this, the final
  /// report firstHit().
  RayHit firstHitCulled(const Eigen::Vector3d& p_W_camera, const Eigen::Vector3d& p_W_feature,
                        bool surface_faces_camera, double capsule_clearance_m,
                        int nearest_capsule) const;
  static constexpr double kCullMarginM = 0.005;

  /// Smallest clearance (segment distance minus radius, m) of the sight line from any robot
  /// capsule, and which (shape index), at the current configuration. Analytic, no Bullet.
  double clearance(const Eigen::Vector3d& p_W_camera, const Eigen::Vector3d& p_W_feature,
                   int* shape) const;

  int shapeCount() const;
  /// "lwr_link_3", "tool" (the peg), "platform", "box", ...
  const std::string& shapeName(int shape) const;
  /// Capsule shapes: world axis end points and radius at the current configuration.
  int capsuleCount() const;
  void capsule(int i, Eigen::Vector3d* c0, Eigen::Vector3d* c1, double* radius) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace samfov::fov
