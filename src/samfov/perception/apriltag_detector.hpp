#pragma once
/// @file
/// AprilTag detection through libapriltag (pimpl: neither OpenCV nor apriltag headers here).
///
/// Pixel convention of the returned corners: OpenCV's (centre of the top-left pixel = (0, 0)).
/// libapriltag 3.3 itself reports corners in a convention where the top-left pixel's centre is
/// (0.5, 0.5) (see kLibApriltagPixelOffset); the detector subtracts that offset.
///
/// With refine_corners, the corners are not libapriltag's but those of a sub-pixel line fit to
/// each quad edge on the full-resolution image (tag_corner_refinement.hpp), optionally in
/// undistorted pixels (setLensUndistortion); libapriltag's raw corners come with it off.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace samfov {

/// libapriltag's corner coordinates minus OpenCV's for the same image point, in pixels.
inline constexpr double kLibApriltagPixelOffset = 0.5;

struct AprilTagParams {
  std::string family = "tag36h11";
  double decimate = 2.0;  // quad_decimate, >= 1
  double sigma = 0.0;     // quad_sigma (Gaussian blur), >= 0
  int threads = 1;        // nthreads, 1..64
  bool refine_edges = true;
  /// Re-fit the quad corners by sub-pixel edge lines on the full-resolution image
  /// (refineQuadCorners), ~0.12 ms per tag. On rendered cam0 images (decimate 1 or 2) it brings
  /// the worst corner from 0.24 px to 0.036 px of the true projection (0.013 px with
  /// setLensUndistortion); on real photos it moves corners by 0.1-0.15 px rms from libapriltag's.
  /// Off (the default) gives libapriltag's raw corners (shifted to OpenCV's convention), which
  /// published raw-corner datasets and the CLI's convention checks hold.
  bool refine_corners = false;
  double decode_sharpening = 0.25;
  int max_hamming = 2;  // detections with more bit errors are dropped (0..3)
};

/// Families libapriltag 3.3 ships, in the spelling `family` accepts.
std::vector<std::string> supportedAprilTagFamilies();

struct TagDetection {
  int id = -1;
  int hamming = 0;
  double decision_margin = 0.0;
  /// libapriltag's det->p order (counter-clockwise in the image around the tag as read:
  /// bottom-left, bottom-right, top-right, top-left of the tag), OpenCV pixel convention.
  std::array<Eigen::Vector2d, 4> corners;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  /// True if refine_corners re-fitted the corners (then H and center follow them); false for
  /// libapriltag's corners (refine_corners off, or the refinement declined: thin bits, few edge
  /// points).
  bool corners_refined = false;
  /// Homography from tag coordinates ([-1,1]^2) to OpenCV pixels (row-major).
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
};

/// Maps between a lens's distorted pixels and undistorted (pinhole) pixels, both in OpenCV's
/// convention. Given to the detector, the corner refinement fits straight edge lines in
/// undistorted pixels, where a tag's edges are straight. Either map may be slow-ish (iterative).
struct LensUndistortion {
  std::function<Eigen::Vector2d(const Eigen::Vector2d&)> undistort;
  std::function<Eigen::Vector2d(const Eigen::Vector2d&)> distort;
};

/// A borrowed 8-bit grey image; row r starts at data + r * stride.
struct GrayImageView {
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  int stride = 0;
};

class AprilTagDetector {
 public:
  /// Throws samfov::Error for an unknown family or parameters out of range (names the field).
  explicit AprilTagDetector(const AprilTagParams& params);
  ~AprilTagDetector();
  AprilTagDetector(AprilTagDetector&&) noexcept;
  AprilTagDetector& operator=(AprilTagDetector&&) noexcept;
  AprilTagDetector(const AprilTagDetector&) = delete;
  AprilTagDetector& operator=(const AprilTagDetector&) = delete;

  /// Detects tags in the whole image; results sorted by id, then by corners. An empty or null
  /// image gives no detections.
  std::vector<TagDetection> detect(const GrayImageView& image);
  /// Detects inside the region [x0, x0+w) x [y0, y0+h) and returns full-image coordinates.
  /// The origin is rounded down to a multiple of 4 * decimate (libapriltag thresholds 4-pixel
  /// tiles of the decimated image), and the region is clipped to the image.
  std::vector<TagDetection> detectInRegion(const GrayImageView& image, int x0, int y0, int w,
                                           int h);

  const AprilTagParams& params() const;

  /// The lens the corner refinement (refine_corners) undoes; empty maps (the default) fit the
  /// edges in image pixels.
  void setLensUndistortion(LensUndistortion lens);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace samfov
