#pragma once
/// @file
/// The distortion remap of the renderer (private, no GL). The scene is rendered as a pinhole
/// image on a canvas large enough to hold every ray of the distorted image; each output pixel
/// then reads the canvas at the undistorted location of its centre.

#include <cstddef>
#include <cstdint>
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

/// The lens map precomputed for a bilinear remap on the CPU (the loop mode's path at supersample
/// 1): per output pixel, the canvas texel index of its top-left tap and the fixed-point weights
/// of the right and lower taps. Clamping at the canvas border is folded in (as GL's
/// clamp-to-edge), so the four taps index, index + 1, index + canvas_width and
/// index + canvas_width + 1 are always inside the canvas.
struct RemapTable {
  static constexpr std::uint32_t kInvalid = 0xFFFFFFFFu;  // no ray: the background colour
  static constexpr int kWeightBits = 15;                  // weights in 1 / 2^15
  int width = 0, height = 0;                              // output image
  int canvas_width = 0, canvas_height = 0;
  struct Tap {
    std::uint32_t index;
    std::uint16_t wx, wy;
  };
  std::vector<Tap> taps;  // width * height, row-major
};

/// Builds the table of `map` (identity maps too). Needs a canvas of at least 2 x 2.
RemapTable buildRemapTable(const LensMap& map);

/// Remaps an RGBA8 canvas (canvas_width * canvas_height * 4 bytes, rows top-down) into RGBA8
/// output pixels (width * height * 4 bytes): bilinear taps, times `exposure`, rounded and clipped
/// to 8 bits (alpha 255); invalid pixels get background_rgb (0..1) times the exposure.
void remapRgba8(const std::uint8_t* canvas, const RemapTable& table, float exposure,
                const float background_rgb[3], std::uint8_t* out);

/// Ground truth of the output pixels from a canvas of (float bits of z_C, label) texels, `stride`
/// words a texel, as the GL resolve pass does at supersample 1: the label of the texel containing
/// the ray's location; its depth, or with distortion (!identity) the bilinear interpolation of
/// inverse depth over the 4 taps when they show the same label. Invalid pixels: label 0, depth
/// 0. Either output may be null.
void remapGroundTruth(const std::uint32_t* canvas, std::size_t stride, const RemapTable& table,
                      bool identity, float* depth, std::uint16_t* labels);

}  // namespace samfov::render_detail
