#pragma once
/// @file
/// Sub-pixel refinement of a tag's quad corners on the full-resolution image, independent of
/// libapriltag's quad fit (which runs on the decimated image and, with refine_edges, nudges each
/// edge by a few gradient samples only).
///
/// Method: along each of the 4 quad edges, away from the corners, the intensity profile across
/// the edge is sampled (bilinear, every 0.25 px over +-R px, R = 0.35 tag bit) and the edge is
/// located at the centroid of the profile's gradient, with the window re-centred on the edge
/// until it stops moving: for a symmetric blur of a step, a window centred on the step gives the
/// step itself however much of the blur it cuts off, and it needs no model of the blur. The
/// tag's next edges, a bit inside (the data bits) and a bit outside (the quiet zone's border),
/// are modelled (Gaussian blur of the measured width) and taken out of the gradient first. A line
/// is fitted per edge to these points (total least squares, Huber-reweighted), adjacent lines are
/// intersected into the corners, and this is repeated from the new corners.
///
/// Accuracy on independent images (tests/unit/perception/test_independent_tag_corners.cpp):
/// 0.014 px rms, 0.041 px worst on tags of 40-55 px warped by exact homographies (8 x 8 sub-samples
/// per pixel) with noise of 2 grey levels, 0.046 / 0.14 px with a Gaussian blur of 1.2 px. On
/// images averaged from only 2 x 2 point samples per pixel, an edge within about a degree of the
/// pixel grid or its diagonals cannot be placed better than +-0.25 px by any method (the image
/// does not change over that range), and a corner between two such edges is off by up to 0.35 px.
///
/// Lens distortion bends a tag's straight edges. With a LensUndistortion the edge points are
/// mapped to undistorted pixels, the lines are fitted and intersected there, and the corners are
/// mapped back: the detector stays camera-free (the caller supplies the two maps, e.g. from a
/// CameraModel through lensUndistortionOf).
///
/// Allocation-free is not a goal (not a real-time path); cost is about 0.5-2 ms per tag of
/// 40-55 px, more with blur (the re-centring takes more rounds; test_independent_tag_corners
/// prints it).

#include <array>
#include <functional>

#include <Eigen/Core>

#include "samfov/perception/apriltag_detector.hpp"

namespace samfov {

struct CameraModel;

struct CornerRefinementOptions {
  int iterations = 2;              // resample-refit rounds from the current corners
  double sample_step_px = 0.25;    // along the profile across an edge
  double edge_spacing_px = 1.0;    // between profiles along an edge
  double max_half_width_px = 3.0;  // R: the profile spans +-R px, R = 0.35 bit clamped
  double min_half_width_px = 1.25;
  /// Tags whose bits are thinner than this across an edge (far, or seen nearly edge-on) are
  /// left to libapriltag: the profile would reach the neighbouring bits' edges.
  double min_bit_px = 2.5;
  double max_corner_shift_px = 2.0;  // larger moves from the input corners are rejected
  double min_contrast = 8.0;         // grey levels across an edge for a profile to count
  int border_bits = 8;               // quad side in tag bits (libapriltag's width_at_border)
};

struct CornerRefinementResult {
  bool ok = false;
  int edge_points = 0;                              // profiles used, over the 4 edges
  std::array<double, 4> edge_rms_px{{0, 0, 0, 0}};  // line-fit residual RMS per edge
};

/// Refines `corners` (4 quad corners in order around the quad, OpenCV pixel convention) in
/// place. On failure (bits thinner than min_bit_px, too few edge points, degenerate lines, a
/// corner moving more than max_corner_shift_px) the corners are left unchanged and ok is false.
CornerRefinementResult refineQuadCorners(const GrayImageView& image,
                                         std::array<Eigen::Vector2d, 4>* corners,
                                         const CornerRefinementOptions& options = {},
                                         const LensUndistortion* lens = nullptr);

/// Homography from tag coordinates to pixels through libapriltag's corner correspondences:
/// det->p[0..3] are the images of (-1, 1), (1, 1), (1, -1), (-1, -1). Exact for 4 corners.
Eigen::Matrix3d homographyFromTagCorners(const std::array<Eigen::Vector2d, 4>& corners);

/// The pixel maps of `cam`'s radtan distortion (undistortPixel and its inverse, same K); empty
/// maps if the camera has no distortion. The returned maps hold a copy of the camera.
LensUndistortion lensUndistortionOf(const CameraModel& cam);

}  // namespace samfov
