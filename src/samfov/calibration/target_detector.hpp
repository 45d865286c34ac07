#pragma once
/// @file
/// Finds a calibration target's points in a grey image, with sub-pixel refinement, and lists the
/// image files of a calibration run. No OpenCV in this header.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "samfov/calibration/calibration_target.hpp"
#include "samfov/perception/apriltag_detector.hpp"
#include "samfov/perception/image_io.hpp"  // GrayImage, loadGrayImage

namespace samfov {

/// The points of a target seen in one image (OpenCV pixel convention).
struct TargetObservation {
  std::vector<int> point_ids;       // indices into CalibrationTarget::points()
  std::vector<Eigen::Vector2d> uv;  // same order as point_ids
  int width = 0;                    // image size
  int height = 0;
  /// True when the chessboard's 180-degree ambiguity could not be resolved (symmetric board),
  /// so the target frame may differ between views (harmless for intrinsics only).
  bool orientation_ambiguous = false;
};

struct TargetDetectorOptions {
  /// cv::cornerSubPix on every point.
  bool subpixel = true;
  /// Half size of the cornerSubPix window in pixels (the window is 2n+1 wide). The default 11 is
  /// OpenCV's calibration sample's, so results compare with OpenCV's own tool. 0: adaptive, the
  /// smallest point spacing in the view times subpixel_spacing_fraction, clamped to 2..11; on
  /// small squares (< ~25 px) this gives cleaner corners (see calib/targets/README.md).
  /// AprilGrid corners always use at most the adaptive window (1/20 of the tag edge), which
  /// stays inside the tag's black border.
  int subpixel_half_window = 11;
  double subpixel_spacing_fraction = 0.3;
  /// AprilGrid: fewer tags than this and the view counts as "target not found".
  int min_tags = 1;
  AprilTagParams apriltag = [] {
    AprilTagParams p;
    p.decimate = 1.0;
    return p;
  }();
};

class TargetDetector {
 public:
  TargetDetector(const CalibrationTarget& target, const TargetDetectorOptions& options = {});
  ~TargetDetector();
  TargetDetector(TargetDetector&&) noexcept;
  TargetDetector& operator=(TargetDetector&&) noexcept;

  /// The target's points, or nullopt when the target is not found. Chessboards are ordered so
  /// that the square diagonally outside point 0 is dark (makeTargetTexture's convention), which
  /// fixes OpenCV's 180-degree ambiguity when rows + cols is odd.
  std::optional<TargetObservation> detect(const GrayImageView& image);

  const CalibrationTarget& target() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Image files of a folder (png, jpg, jpeg, bmp, tif, tiff, pgm, ppm; sorted by name), or of a
/// glob pattern. Throws samfov::Error naming `dir_or_glob` when nothing matches.
std::vector<std::string> listImageFiles(const std::string& dir_or_glob);

}  // namespace samfov
