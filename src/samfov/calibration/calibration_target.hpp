#pragma once
/// @file
/// Planar calibration targets (chessboard, grid of standard AprilTags) described in a YAML file,
/// their metric points, and a printable/renderable texture of them.
///
/// Target frame T: origin at the first point (chessboard: the first inner corner; aprilgrid: the
/// top-left corner of the black border of tag `first_id`), x right and y down along the printed
/// target, z into it (as the render module's planar texture).
///
/// YAML:
///   chessboard: {type: chessboard, rows: 6, cols: 9, square_m: 0.025}      # inner corners
///   aprilgrid:  {type: aprilgrid, rows: 6, cols: 6, tag_size_m: 0.088, spacing_ratio: 0.3,
///                first_id: 0}                                             # standard tag36h11
/// tag_size_m is the edge of a tag's black border (libapriltag's convention); spacing_ratio is the
/// white gap between tags over tag_size_m. Kalibr's aprilgrid PDFs use tags with 2-bit black
/// borders, which libapriltag's tag36h11 decoder does not read: print our own grid instead.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace samfov {

enum class TargetType { kChessboard, kAprilGrid };

struct CalibrationTarget {
  TargetType type = TargetType::kChessboard;
  int rows = 0;  // chessboard: inner corners per column; aprilgrid: tags per column
  int cols = 0;  // chessboard: inner corners per row; aprilgrid: tags per row
  double square_m = 0.0;
  double tag_size_m = 0.0;
  double spacing_ratio = 0.0;
  int first_id = 0;

  /// Number of point ids: rows*cols corners, or 4 corners per tag.
  int pointCount() const;
  /// p_T of every point id. Chessboard id = r*cols + c (OpenCV's order); aprilgrid id =
  /// 4*(tag_id - first_id) + k with k in libapriltag's det->p order (bottom-left, bottom-right,
  /// top-right, top-left of the tag as read).
  std::vector<Eigen::Vector3d> points() const;
  /// Distance between neighbouring tag origins (aprilgrid).
  double tagPitch() const;
  /// Short description, e.g. "chessboard 6x9 inner corners, 0.025 m squares".
  std::string describe() const;
};

/// Reads a target YAML. Throws samfov::Error naming the file and the field for a missing file,
/// an unknown `type`, an unknown key or a value out of range.
CalibrationTarget loadCalibrationTarget(const std::string& path);
/// Same from YAML text; `name` stands in for the file name.
CalibrationTarget parseCalibrationTarget(const std::string& yaml_text, const std::string& name);

/// An 8-bit grey picture of a target with square pixels of `pixel_size_m`.
/// The texture frame has its origin at the picture's top-left corner (the outer edge of pixel
/// (0, 0)), x right, y down; `T_texture_target` places the target frame T in it.
struct TargetTexture {
  int width = 0;
  int height = 0;
  std::vector<unsigned char> gray;  // row-major, width * height
  double pixel_size_m = 0.0;
  Eigen::Isometry3d T_texture_target = Eigen::Isometry3d::Identity();
  double widthM() const { return width * pixel_size_m; }
  double heightM() const { return height * pixel_size_m; }
};

/// Draws the target with a white margin of `margin_m` around it. Chessboard: the square
/// diagonally outside the first inner corner is black. AprilGrid: libapriltag's own tag36h11
/// bit patterns. `pixel_size_m` must divide the square (or tag bit) size well for sharp edges.
TargetTexture makeTargetTexture(const CalibrationTarget& target, double pixel_size_m,
                                double margin_m);

}  // namespace samfov
