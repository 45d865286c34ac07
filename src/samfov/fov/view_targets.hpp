#pragma once
/// @file
/// What the robot believes about its targets, and the points of them that cam0 should see.
/// The FoV optimizer never sees the simulator's truth: its targets come from the tracker's
/// estimates, a scene file, or a `samfov detect` line, all carried into W.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "samfov/model/scene.hpp"

namespace samfov {
struct TargetEstimate;
}

namespace samfov::fov {

/// The box (with its tag layout) and the hole, each known or not.
struct ViewTargets {
  /// Box frame O (top-face centre, z up) in W, when the box is known.
  std::optional<Eigen::Isometry3d> T_W_O;
  Eigen::Vector3d box_size_m{0.4, 0.3, 0.3};
  std::vector<TagMarker> tags;  // poses in O
  /// Hole frame H (mouth centre, z out of the box) in W, when the hole is known. Its x axis is
  /// arbitrary: only the axis matters.
  std::optional<Eigen::Isometry3d> T_W_H;
  double hole_diameter_m = 0.03;

  bool empty() const { return !T_W_O && !T_W_H; }
};

/// Every target of a scene, at the scene's poses (a scene file, or a planner's belief).
ViewTargets targetsFromScene(const Scene& scene);

/// The tracker's estimates (kTracking only) with the box geometry and tag layout of `layout`.
ViewTargets targetsFromEstimates(const Scene& layout, const TargetEstimate& box,
                                 const TargetEstimate& hole);

enum class FeatureKind { kTagCorner, kTagCentre, kHoleRim, kHoleCentre };
const char* toString(FeatureKind kind);

/// One point cam0 should see.
struct ViewFeature {
  std::string name;  // "tag0.c0".."tag0.c3", "tag0.centre", "hole.rim00", "hole.centre"
  FeatureKind kind = FeatureKind::kTagCorner;
  int tag_id = -1;  // for tag features
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  /// Outward normal of the surface the point lies on (a tag's face, the box top around the hole).
  Eigen::Vector3d n_W = Eigen::Vector3d::UnitZ();
};

/// The 4 corners and the centre of every tag of a known box, then `hole_rim_points` points of
/// the hole's rim (the mouth circle) and its centre.
std::vector<ViewFeature> makeFeatures(const ViewTargets& targets, int hole_rim_points);

}  // namespace samfov::fov
