#include "samfov/model/scene.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "samfov/core/error.hpp"
#include "samfov/core/yaml_util.hpp"
#include "samfov/model/urdf_loader.hpp"

namespace samfov {

Eigen::Isometry3d Scene::T_O_H() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = hole_center_O;
  return T;
}

const TagMarker* Scene::findTag(int id) const {
  for (const TagMarker& tag : tags) {
    if (tag.id == id) return &tag;
  }
  return nullptr;
}

std::array<Eigen::Vector3d, 4> tagCornersInTag(double size_m) {
  const double h = 0.5 * size_m;
  return {Eigen::Vector3d(-h, h, 0.0), Eigen::Vector3d(h, h, 0.0), Eigen::Vector3d(h, -h, 0.0),
          Eigen::Vector3d(-h, -h, 0.0)};
}

std::array<Eigen::Vector3d, 4> tagCornersInBox(const TagMarker& tag) {
  std::array<Eigen::Vector3d, 4> corners = tagCornersInTag(tag.size_m);
  for (Eigen::Vector3d& c : corners) c = tag.T_O_tag * c;
  return corners;
}

// The largest length a scene file may give (m): a lab, not a typo such as 1e300.
constexpr double kMaxLengthM = 1000.0;

Scene loadScene(const std::string& path) {
  const yaml::Node root = yaml::loadFile(path);
  root.requireOnlyKeys({"family", "floor", "box", "hole", "tags"});
  Scene scene;
  scene.source_file = path;
  scene.family = root.getString("family", scene.family);

  if (root.has("floor")) {
    const yaml::Node floor = root["floor"];
    floor.requireOnlyKeys({"z_m", "size_m"});
    scene.floor_z_m = floor.getDouble("z_m", 0.0);
    if (floor.has("size_m")) {
      const std::vector<double> s = floor["size_m"].asDoubles(2);
      // Bounded like every scene length (kMaxLengthM), so the renderer's floor stays finite.
      if (!(s[0] > 0.0 && s[1] > 0.0 && s[0] <= kMaxLengthM && s[1] <= kMaxLengthM)) {
        floor["size_m"].fail("expected two positive sizes, at most 1000 m");
      }
      scene.floor_size_m = {s[0], s[1]};
    }
  }

  const yaml::Node box = root["box"];
  box.requireOnlyKeys({"size_m", "T_W_O"});
  scene.box_size_m = box["size_m"].asVector3();
  if ((scene.box_size_m.array() <= 0.0).any() || (scene.box_size_m.array() > kMaxLengthM).any()) {
    box["size_m"].fail("expected positive sizes, at most 1000 m");
  }
  scene.T_W_O = yaml::asPoseXyzRpyDeg(box["T_W_O"]);

  const yaml::Node hole = root["hole"];
  hole.requireOnlyKeys({"center_O", "diameter_m", "depth_m", "rim_width_m", "chamfer_m"});
  scene.hole_center_O = hole["center_O"].asVector3();
  scene.hole_diameter_m = hole["diameter_m"].asDouble();
  scene.hole_depth_m = hole["depth_m"].asDouble();
  scene.hole_rim_width_m = hole.getDouble("rim_width_m", scene.hole_rim_width_m);
  if (scene.hole_diameter_m <= 0.0) hole["diameter_m"].fail("expected a positive diameter");
  if (scene.hole_depth_m <= 0.0) hole["depth_m"].fail("expected a positive depth");
  if (scene.hole_diameter_m > kMaxLengthM || scene.hole_depth_m > kMaxLengthM) {
    hole.fail("expected diameter_m and depth_m at most 1000 m");
  }
  if (!(scene.hole_rim_width_m >= 0.0 && scene.hole_rim_width_m <= kMaxLengthM)) {
    hole["rim_width_m"].fail("expected a width in [0, 1000] m");
  }
  scene.hole_chamfer_m = hole.getDouble("chamfer_m", scene.hole_chamfer_m);
  if (hole.has("chamfer_m")) {
    // The material between the bore and the nearest side face of the box.
    const double box_margin =
        std::min(0.5 * scene.box_size_m.x() - std::abs(scene.hole_center_O.x()),
                 0.5 * scene.box_size_m.y() - std::abs(scene.hole_center_O.y())) -
        0.5 * scene.hole_diameter_m;
    if (scene.hole_chamfer_m < 0.0) hole["chamfer_m"].fail("expected a chamfer width >= 0");
    if (scene.hole_chamfer_m >= scene.hole_depth_m) {
      hole["chamfer_m"].fail("expected a chamfer narrower than the hole's depth");
    }
    if (scene.hole_chamfer_m >= box_margin) {
      hole["chamfer_m"].fail("expected a chamfer narrower than the box margin around the hole (" +
                             std::to_string(box_margin) + " m)");
    }
  }

  const yaml::Node tags = root["tags"];
  if (!tags.isSequence() || tags.size() == 0) tags.fail("expected a non-empty list of tags");
  std::set<int> ids;
  for (std::size_t i = 0; i < tags.size(); ++i) {
    const yaml::Node t = tags.at(i);
    t.requireOnlyKeys({"id", "size_m", "T_O_tag"});
    TagMarker tag;
    tag.id = t["id"].asInt();
    tag.size_m = t["size_m"].asDouble();
    if (tag.size_m <= 0.0 || tag.size_m > kMaxLengthM) {
      t["size_m"].fail("expected a positive tag size, at most 1000 m");
    }
    if (!ids.insert(tag.id).second) t["id"].fail("duplicate tag id " + std::to_string(tag.id));
    tag.T_O_tag = yaml::asPoseXyzRpyDeg(t["T_O_tag"]);
    scene.tags.push_back(tag);
  }
  return scene;
}

std::string defaultScenePath() { return modelsDir() + "/scene.yaml"; }

}  // namespace samfov
