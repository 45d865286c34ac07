#include "samfov/fov/view_targets.hpp"

#include <cmath>
#include <cstdio>

#include "samfov/perception/target_tracker.hpp"

namespace samfov::fov {

ViewTargets targetsFromScene(const Scene& scene) {
  ViewTargets t;
  t.T_W_O = scene.T_W_O;
  t.box_size_m = scene.box_size_m;
  t.tags = scene.tags;
  t.T_W_H = scene.T_W_H();
  t.hole_diameter_m = scene.hole_diameter_m;
  return t;
}

ViewTargets targetsFromEstimates(const Scene& layout, const TargetEstimate& box,
                                 const TargetEstimate& hole) {
  ViewTargets t;
  t.box_size_m = layout.box_size_m;
  t.tags = layout.tags;
  t.hole_diameter_m = layout.hole_diameter_m;
  if (box.status == TargetStatus::kTracking) t.T_W_O = box.T_W;
  if (hole.status == TargetStatus::kTracking) t.T_W_H = hole.T_W;
  return t;
}

const char* toString(FeatureKind kind) {
  switch (kind) {
    case FeatureKind::kTagCorner:
      return "tag_corner";
    case FeatureKind::kTagCentre:
      return "tag_centre";
    case FeatureKind::kHoleRim:
      return "hole_rim";
    case FeatureKind::kHoleCentre:
      return "hole_centre";
  }
  return "unknown";
}

std::vector<ViewFeature> makeFeatures(const ViewTargets& targets, int hole_rim_points) {
  std::vector<ViewFeature> out;
  if (targets.T_W_O) {
    for (const TagMarker& tag : targets.tags) {
      const Eigen::Isometry3d T_W_tag = *targets.T_W_O * tag.T_O_tag;
      // The tag frame's z points into the face: the outward normal is -z.
      const Eigen::Vector3d n_W = -T_W_tag.linear().col(2);
      const std::string prefix = "tag" + std::to_string(tag.id);
      const auto corners = tagCornersInTag(tag.size_m);
      for (int c = 0; c < 4; ++c) {
        out.push_back({prefix + ".c" + std::to_string(c), FeatureKind::kTagCorner, tag.id,
                       T_W_tag * corners[c], n_W});
      }
      out.push_back(
          {prefix + ".centre", FeatureKind::kTagCentre, tag.id, T_W_tag.translation(), n_W});
    }
  }
  if (targets.T_W_H) {
    const Eigen::Isometry3d& T_W_H = *targets.T_W_H;
    const Eigen::Vector3d n_W = T_W_H.linear().col(2);
    const double radius = 0.5 * targets.hole_diameter_m;
    for (int i = 0; i < hole_rim_points; ++i) {
      const double a = 2.0 * M_PI * i / hole_rim_points;
      char name[32];
      std::snprintf(name, sizeof(name), "hole.rim%02d", i);
      out.push_back({name, FeatureKind::kHoleRim, -1,
                     T_W_H * Eigen::Vector3d(radius * std::cos(a), radius * std::sin(a), 0.0),
                     n_W});
    }
    out.push_back({"hole.centre", FeatureKind::kHoleCentre, -1, T_W_H.translation(), n_W});
  }
  return out;
}

}  // namespace samfov::fov
