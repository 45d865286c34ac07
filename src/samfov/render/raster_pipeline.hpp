#pragma once
/// @file
/// The GL pipeline behind SceneRenderer and renderPlanarTarget (private; GL names are plain
/// unsigned ints so that no GL header leaks). Every function here needs a live GlScope.
///
/// Pass 1 renders the draw items at k x the canvas resolution into an RGBA8 colour texture and an
/// RG32UI texture holding (float bits of z_C, label). The projection is built from the intrinsics
/// so that GL's window coordinate (pixel centres at +0.5) equals k (u + 0.5) for the OpenCV pixel
/// u, and GL's row 0 is the image's top row (the y axis is flipped in the projection, so no row
/// flip is needed on readback). Pass 2 runs once per output pixel: it looks up the canvas location
/// of the pixel's ray (LensMap), box-filters the k x k footprint there (bilinear taps; exact
/// texel centres when there is no distortion) and copies depth and label from the hi-res texel
/// containing that location. Only the output resolution is read back. Without depth and labels
/// (RenderOptions::want_depth, want_labels) both passes use colour-only programs and buffers
/// (RGBA8 output) that give the same colour values.
///
/// The GL objects persist across frames: lens maps (with their GL textures) are cached per camera
/// and distortion setting, supersampled and output framebuffers per size, and the readback
/// buffers are reused, so that alternating cameras costs no rebuild or reallocation.

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "samfov/render/mesh_builder.hpp"
#include "samfov/render/scene_renderer.hpp"

namespace samfov::render_detail {

class GpuMesh {
 public:
  explicit GpuMesh(const MeshData& mesh);
  ~GpuMesh();
  GpuMesh(const GpuMesh&) = delete;
  GpuMesh& operator=(const GpuMesh&) = delete;
  void draw() const;

 private:
  unsigned int vao_ = 0, vbo_ = 0, ibo_ = 0;
  int index_count_ = 0;
};

/// A single-channel texture. `smooth`: trilinear mip-mapped (anisotropic where available), for
/// markers and targets; otherwise nearest, for the floor tiles.
class GpuTexture {
 public:
  GpuTexture(int width, int height, const std::uint8_t* gray, bool smooth);
  ~GpuTexture();
  GpuTexture(const GpuTexture&) = delete;
  GpuTexture& operator=(const GpuTexture&) = delete;
  unsigned int id() const { return id_; }

 private:
  unsigned int id_ = 0;
};

struct DrawItem {
  const GpuMesh* mesh = nullptr;
  Eigen::Isometry3d T_C_model = Eigen::Isometry3d::Identity();
  Eigen::Vector3f albedo{1.0f, 1.0f, 1.0f};
  const GpuTexture* texture = nullptr;  // multiplies the albedo
  bool lit = true;                      // Lambertian; false: radiance = albedo * texture
  bool push_back = false;  // polygon offset away from the camera, so coplanar decals win
  std::uint16_t label = 0;
  /// Texture coordinates in [inner_margin, 1 - inner_margin]^2 get inner_label (tags' black
  /// square); a negative margin disables it.
  float inner_margin = -1.0f;
  std::uint16_t inner_label = 0;
};

struct FrameSpec {
  Eigen::Vector3f background{0.0f, 0.0f, 0.0f};         // radiance where no surface is hit
  Eigen::Vector3d light_C = -Eigen::Vector3d::UnitZ();  // unit vector toward the light, in C
  float ambient = 0.3f;
  double near_m = 0.01;
  double far_m = 100.0;
};

/// Throws samfov::Error if the camera or the options are unusable.
void validateCameraAndOptions(const CameraModel& cam, const RenderOptions& options);

/// Renders the items as seen by `cam` and fills result's width, height, gray, rgb, depth_m and
/// labels (those the options want; the others are emptied), reusing their storage.
void rasterize(const CameraModel& cam, const RenderOptions& options, const FrameSpec& frame,
               const std::vector<DrawItem>& items, RenderResult* result);

}  // namespace samfov::render_detail
