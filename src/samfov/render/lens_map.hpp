#pragma once
/// @file
/// The distortion remap of the renderer (private, no GL). The scene is rendered as a pinhole
/// image on a canvas large enough to hold every ray of the distorted image; each output pixel
/// then reads the canvas at the undistorted location of its centre.

#include <vector>

namespace samfov {
struct CameraModel;
}

namespace samfov::render_detail {

/// Maps output (distorted) pixels to canvas (pinhole) pixels, both in OpenCV's convention.
/// Canvas pixel = undistorted pixel + (offset_u, offset_v): the canvas is the camera's pinhole
/// image grown by whole pixels on each side.
struct LensMap {
  int width = 0, height = 0;                // output image
  int canvas_width = 0, canvas_height = 0;  // pinhole canvas
  int offset_u = 0, offset_v = 0;           // canvas margin on the left and at the top
  bool identity = true;                     // no distortion: canvas == image, map is the identity
  /// 2 floats per output pixel (row-major, top row first): canvas (u, v) of the pixel centre's
  /// ray, or kInvalid where the lens model cannot be inverted.
  std::vector<float> source;
  static constexpr float kInvalid = -1.0e30f;
};

/// Undistorts normalised image coordinates (x_d, y_d) -> (x, y) for OpenCV's radtan model by
/// Newton's method; false where it does not converge or the model folds over (det J <= 0).
bool undistortRadtan(const double distortion[5], double x_d, double y_d, double* x, double* y);

/// Builds the map for `cam` (identity when !distort or the camera has no distortion). Margins are
/// capped at max_margin pixels per side; rays beyond the cap are marked invalid.
LensMap buildLensMap(const CameraModel& cam, bool distort, int max_margin);

}  // namespace samfov::render_detail
