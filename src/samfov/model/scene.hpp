#pragma once
/// @file
/// The workspace: floor, the box with its hole, and the AprilTag markers on the box
/// (models/scene.yaml documents every field and frame).

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace samfov {

/// An AprilTag marker. Its frame is libapriltag's: origin at the centre, x right, y down as the
/// tag is read, z into the tag face.
struct TagMarker {
  int id = 0;
  double size_m = 0.0;  // edge of the black square (the tag's "size" in apriltag's sense)
  Eigen::Isometry3d T_O_tag = Eigen::Isometry3d::Identity();
};

struct Scene {
  std::string source_file;
  std::string family = "tag36h11";
  double floor_z_m = 0.0;
  Eigen::Vector2d floor_size_m{6.0, 6.0};
  Eigen::Vector3d box_size_m{0.4, 0.3, 0.3};
  Eigen::Isometry3d T_W_O = Eigen::Isometry3d::Identity();  // box frame at its top-face centre
  Eigen::Vector3d hole_center_O = Eigen::Vector3d::Zero();
  double hole_diameter_m = 0.03;
  double hole_depth_m = 0.06;
  double hole_rim_width_m = 0.006;
  /// Width of a 45 deg chamfer at the mouth (0: a sharp edge): the mouth's radius is
  /// hole_diameter_m / 2 + hole_chamfer_m at the top face, narrowing to the bore at
  /// hole_chamfer_m below it. loadScene() requires 0 <= chamfer < min(depth, box margin), the box
  /// margin being the material between the bore and the nearest side face of the box.
  double hole_chamfer_m = 0.0;
  std::vector<TagMarker> tags;

  /// Pose of the hole frame H in the box frame (z up, out of the box).
  Eigen::Isometry3d T_O_H() const;
  Eigen::Isometry3d T_W_H() const { return T_W_O * T_O_H(); }
  const TagMarker* findTag(int id) const;
};

/// Corners of a tag in the tag frame, in libapriltag's det->p order:
/// (-s/2, s/2), (s/2, s/2), (s/2, -s/2), (-s/2, -s/2), z = 0 (as estimate_tag_pose uses them).
std::array<Eigen::Vector3d, 4> tagCornersInTag(double size_m);
/// The same corners in the box frame O.
std::array<Eigen::Vector3d, 4> tagCornersInBox(const TagMarker& tag);

/// Loads a scene file; every error names the file and the field. Unknown keys are errors.
Scene loadScene(const std::string& path);
/// models/scene.yaml of this source tree.
std::string defaultScenePath();

}  // namespace samfov
