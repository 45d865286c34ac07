#pragma once
/// @file
/// Offscreen renderer of the SAM workspace and of planar calibration targets (OpenGL ES 3 through
/// EGL's surfaceless Mesa platform, headless). No EGL/GL headers here: the GL state is private.
///
/// Image formation, in this order: the scene is rendered as a pinhole image (the camera's own
/// fx, fy, cx, cy; supersampled by `supersample` and box-filtered down), then the lens distortion
/// is applied by remapping (each output pixel is undistorted to its source location in the
/// pinhole image, bilinear), then exposure, motion blur and seeded Gaussian noise; images are
/// quantised last. Pixel convention: OpenCV's (the centre of the top-left pixel is (0, 0)); rows
/// top-down. Ground truth comes from the supersamples, unfiltered: a pixel's label is that of the
/// supersample containing its centre's ray (exactly the centre for odd k without distortion, else
/// within 0.5/k px); its depth is that supersample's, or with distortion the inverse-depth
/// interpolation of the 4 supersamples around the ray when they show the same surface.
///
/// A renderer needs a GL context. All renderers of a process share one EGL context, created on
/// first use; rendering is serialised by a mutex, so renderers may be used from several threads
/// (one frame at a time). If EGL cannot initialise, construction throws samfov::Error. The GL
/// programs, framebuffers (per size) and lens maps (per camera) persist across frames, so
/// alternating cameras rebuilds nothing.
///
/// Closed loops (cameras at 30 Hz inside a 1 kHz simulation) use loopRenderOptions() and the
/// render overload that fills a caller-owned RenderResult: ~10x cheaper than the default options
/// (supersample 3, exact noise, full ground truth), which stay the reference for offline use.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "samfov/core/types.hpp"

namespace samfov {

struct CameraModel;
struct RobotModel;
struct Scene;

/// Values of RenderResult::labels (one per pixel, what the pixel-centre ray hits first).
enum RenderLabel : std::uint16_t {
  kLabelNone = 0,          // nothing (beyond the floor)
  kLabelFloor = 1,         // the floor plane
  kLabelBox = 2,           // the box faces (outside the tags)
  kLabelHole = 3,          // the hole's recess: its wall and bottom, seen through the mouth
  kLabelHoleRim = 4,       // the rim ring around the mouth, on the top face
  kLabelArm = 5,           // arm link capsules
  kLabelPeg = 6,           // the peg (the capsule of the "tool" link)
  kLabelPlanarTarget = 7,  // the texture of renderPlanarTarget
  kLabelTagBase = 1000,    // tag with id i: 1000 + i, over its black-border square (size_m);
                           // its white quiet zone outside that square is labelled kLabelBox
};

inline bool isTagLabel(std::uint16_t label) { return label >= kLabelTagBase; }
inline int tagIdOfLabel(std::uint16_t label) { return static_cast<int>(label) - kLabelTagBase; }

struct RenderOptions {
  bool distort = true;                 // apply the camera's lens distortion (false: pinhole image)
  double noise_std = 0.0;              // Gaussian sensor noise, grey levels (0..255 scale)
  double motion_blur_px = 0.0;         // length of a linear motion blur, pixels (0: none)
  double motion_blur_angle_rad = 0.0;  // direction of the blur in the image, from +u toward +v
  double exposure = 1.0;               // gain on the rendered radiance before noise and clipping
  int supersample = 3;                 // k: render at k x resolution, box-filter k x k (1..8)
  std::uint64_t seed = 0;              // noise seed: equal seeds give identical images
  bool draw_robot = true;              // draw the arm capsules and the peg
  /// Pose of the robot's chain root in W (identity: the root is W). A suspended platform's tilt
  /// moves the whole robot about the suspension point while the scene stays.
  Eigen::Isometry3d T_W_robot = Eigen::Isometry3d::Identity();
  /// Noise from a fixed table of 4096 normal quantiles indexed by 12-bit fields of a SplitMix64
  /// stream (render_detail::FastGaussianStream: >10x cheaper; tails cut at 3.7 sigma) instead of
  /// SplitMix64 + Marsaglia's polar method. Still seeded: equal seeds give identical images (but
  /// other noise than with fast_noise = false).
  bool fast_noise = false;
  /// At supersample 1: apply the lens map on the CPU (a precomputed table of bilinear taps per
  /// camera) to the read-back pinhole canvas instead of GL's resolve pass, ~4x cheaper on
  /// llvmpipe. Grey levels agree with the GL path within 2 (on steep edges; ~99% are equal),
  /// labels exactly, depth to float rounding. Ignored at supersample > 1.
  bool fast_remap = false;
  /// What to fill; a buffer not wanted is left empty (size 0). Without depth and labels the
  /// renderer draws, filters and reads back colour only (no ground-truth buffer at all).
  bool want_rgb = true;
  bool want_depth = true;
  bool want_labels = true;
};

/// The closed-loop preset: supersample 1, fast_remap, fast_noise, grey and RGB only (no depth, no
/// labels); the other fields keep their defaults (distort on, no noise, seed 0): set noise_std,
/// seed, motion blur and, when needed, want_labels / want_depth on the copy. Without
/// supersampling, silhouettes (box, arm) alias, but the tags' edges are filtered by their
/// mip-mapped textures and the bilinear remap: refined AprilTag corners on cam0 with noise are
/// within 0.019 px rms / 0.038 px worst of the truth, against 0.016 / 0.040 px at the default 3x
/// (tests/unit/render/test_loop_mode.cpp). Use it with the render overload that fills a
/// caller-owned RenderResult, so that the image buffers are reused across frames.
RenderOptions loopRenderOptions();

struct RenderResult {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> gray;  // width*height, row-major, top row first
  /// width*height*3, RGB. gray = 0.299 R + 0.587 G + 0.114 B of the same radiance; the noise
  /// sample of a pixel is shared by its three channels and its grey value (a mono sensor).
  std::vector<std::uint8_t> rgb;
  /// width*height, metres along the optical axis (z in C) of the surface hit by the pixel-centre
  /// ray; 0 where nothing is hit.
  std::vector<float> depth_m;
  std::vector<std::uint16_t> labels;  // width*height, RenderLabel values
  Eigen::Isometry3d T_C_W = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_C_O = Eigen::Isometry3d::Identity();  // box (identity for planar targets)
  Eigen::Isometry3d T_C_H = Eigen::Isometry3d::Identity();  // hole (identity for planar targets)
  std::map<int, Eigen::Isometry3d> T_C_tag;  // every tag of the scene, visible or not

  std::uint8_t grayAt(int u, int v) const { return gray[static_cast<std::size_t>(v) * width + u]; }
  float depthAt(int u, int v) const { return depth_m[static_cast<std::size_t>(v) * width + u]; }
  std::uint16_t labelAt(int u, int v) const {
    return labels[static_cast<std::size_t>(v) * width + u];
  }
};

/// Renders the workspace of a Scene and the arm of a RobotModel (its collision capsules, which
/// include the peg) at a joint configuration. Lambertian shading, one fixed directional light.
class SceneRenderer {
 public:
  /// Builds the meshes and the tag textures (from the scene family's own bit patterns).
  /// Throws samfov::Error if EGL/GLES cannot initialise or the tag family is unknown.
  SceneRenderer(const RobotModel& model, const Scene& scene);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  /// Renders what camera `cam` at pose T_W_C (optical frame) sees with the robot at q.
  /// Throws samfov::Error on an invalid camera (size, focal lengths) or options.
  RenderResult render(const CameraModel& cam, const Eigen::Isometry3d& T_W_C, const VectorN& q,
                      const RenderOptions& options = RenderOptions()) const;
  /// The same into a caller-owned result, whose buffers are reused (no allocation once they are
  /// large enough): the images are bit-identical to the other overload's for the same arguments.
  /// Buffers the options do not want are emptied. `result` must not be null.
  void render(const CameraModel& cam, const Eigen::Isometry3d& T_W_C, const VectorN& q,
              const RenderOptions& options, RenderResult* result) const;

  const Scene& scene() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A grey texture of known metric size for renderPlanarTarget. The target frame T has its origin
/// at the texture's top-left corner (the outer corner of texel (0, 0)), x right along the texture
/// rows, y down along its columns, z into the target: texel (col, row) covers
/// [col, col+1] x [row, row+1] * (width_m / width, height_m / height).
struct PlanarTexture {
  int width = 0;                   // texels
  int height = 0;                  // texels
  std::vector<std::uint8_t> gray;  // width*height, row-major, top row first
  double width_m = 0.0;
  double height_m = 0.0;
  std::uint8_t background = 128;  // grey level of the rays that miss the target
};

/// A chessboard of squares_x by squares_y squares of edge square_m, the top-left square black,
/// surrounded by a white margin of margin_m (rounded to whole texels), at px_per_square texels per
/// square; black is grey level 20 and white 235, so that noise is not clipped. Its inner
/// corners, (squares_x-1) x (squares_y-1), are at chessboardCornersInTarget.
PlanarTexture makeChessboardTexture(int squares_x, int squares_y, double square_m, double margin_m,
                                    int px_per_square = 32);
/// Inner corners of that chessboard in the target frame T (z = 0), row-major from the top-left,
/// the order of cv::findChessboardCorners for an upright board.
std::vector<Eigen::Vector3d> chessboardCornersInTarget(int squares_x, int squares_y,
                                                       double square_m, double margin_m);

/// An AprilTag grid (like Kalibr's aprilgrid): rows x cols tags of black-square edge tag_size_m,
/// gap spacing_m between neighbouring black squares, ids first_id, first_id+1, ... row-major
/// from the top-left, tags upright (read with x right, y down), surrounded by margin_m of white.
struct AprilGridSpec {
  std::string family = "tag36h11";
  int rows = 6;
  int cols = 6;
  double tag_size_m = 0.04;
  double spacing_m = 0.012;
  double margin_m = 0.02;
  int first_id = 0;
  int px_per_cell = 8;  // texels per tag bit cell
};
/// Throws samfov::Error on an unknown family or an id beyond the family's code count.
PlanarTexture makeAprilGridTexture(const AprilGridSpec& spec);
/// Pose T_T_tag of every tag of the grid (id -> pose; tag frame as in model/scene.hpp: origin at
/// the tag centre, x right, y down, z into the face), so tagCornersInTag gives its corners.
std::map<int, Eigen::Isometry3d> aprilGridTagPoses(const AprilGridSpec& spec);

/// Renders a planar target at pose T_C_T (unlit: the texture's grey value times the exposure),
/// with the same image formation as SceneRenderer::render. Labels are kLabelPlanarTarget on the
/// target and kLabelNone elsewhere. Throws samfov::Error on an invalid camera, texture or EGL.
RenderResult renderPlanarTarget(const CameraModel& cam, const Eigen::Isometry3d& T_C_T,
                                const PlanarTexture& texture,
                                const RenderOptions& options = RenderOptions());

}  // namespace samfov
