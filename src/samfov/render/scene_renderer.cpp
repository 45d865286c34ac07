#include "samfov/render/scene_renderer.hpp"

#include <cmath>

#include "samfov/core/error.hpp"
#include "samfov/model/kinematics.hpp"
#include "samfov/model/robot_data.hpp"
#include "samfov/model/robot_model.hpp"
#include "samfov/model/scene.hpp"
#include "samfov/perception/camera_model.hpp"
#include "samfov/render/gl_context.hpp"
#include "samfov/render/mesh_builder.hpp"
#include "samfov/render/raster_pipeline.hpp"
#include "samfov/render/tag_image.hpp"

namespace samfov {

using render_detail::DrawItem;
using render_detail::GpuMesh;
using render_detail::GpuTexture;

namespace {

// Appearance of the default scene (albedos, linear radiance in [0, 1]) and its light.
const Eigen::Vector3f kFloorAlbedo(0.55f, 0.55f, 0.52f);
const Eigen::Vector3f kBoxAlbedo(0.74f, 0.68f, 0.58f);
const Eigen::Vector3f kTagAlbedo(1.0f, 1.0f, 1.0f);
const Eigen::Vector3f kRimAlbedo(0.95f, 0.95f, 0.95f);
const Eigen::Vector3f kHoleWallAlbedo(0.10f, 0.10f, 0.10f);
const Eigen::Vector3f kHoleBottomAlbedo(0.03f, 0.03f, 0.03f);
const Eigen::Vector3f kArmAlbedo(0.92f, 0.50f, 0.12f);
const Eigen::Vector3f kPegAlbedo(0.76f, 0.77f, 0.80f);
const Eigen::Vector3d kTowardLight_W = Eigen::Vector3d(0.35, -0.25, 1.0).normalized();
constexpr float kAmbient = 0.35f;
constexpr double kFloorTile_m = 0.5;  // floor checker tiles, for a sense of scale
constexpr int kTagPxPerCell = 16;     // tag texture resolution
constexpr int kHoleSegments = 128;
constexpr const char* kPegLink = "tool";

}  // namespace

struct SceneRenderer::Impl {
  RobotModel model;
  Scene scene;
  std::unique_ptr<GpuMesh> floor, box_sides, top_face, rim, hole_wall, hole_bottom;
  std::unique_ptr<GpuTexture> floor_texture;
  struct TagGpu {
    int id = 0;
    Eigen::Isometry3d T_O_tag;
    float inner_margin = 0.0f;
    std::unique_ptr<GpuMesh> quad;
    std::unique_ptr<GpuTexture> texture;
  };
  std::vector<TagGpu> tags;
  struct CapsuleGpu {
    int body = -1;
    Eigen::Isometry3d T_body_capsule;
    bool peg = false;
    std::unique_ptr<GpuMesh> mesh;
  };
  std::vector<CapsuleGpu> capsules;

  void build();
};

void SceneRenderer::Impl::build() {
  using render_detail::makeQuad;
  // Floor, centred on W's origin, normal up.
  const double fx = 0.5 * scene.floor_size_m.x(), fy = 0.5 * scene.floor_size_m.y();
  const double z = scene.floor_z_m;
  floor = std::make_unique<GpuMesh>(
      makeQuad({-fx, -fy, z}, {fx, -fy, z}, {fx, fy, z}, {-fx, fy, z}, Eigen::Vector3d::UnitZ()));
  const int tiles_x =
      std::max(1, static_cast<int>(std::lround(scene.floor_size_m.x() / kFloorTile_m)));
  const int tiles_y =
      std::max(1, static_cast<int>(std::lround(scene.floor_size_m.y() / kFloorTile_m)));
  std::vector<std::uint8_t> checker(static_cast<std::size_t>(tiles_x) * tiles_y);
  for (int r = 0; r < tiles_y; ++r) {
    for (int c = 0; c < tiles_x; ++c) checker[r * tiles_x + c] = ((r + c) % 2 == 0) ? 255 : 215;
  }
  floor_texture = std::make_unique<GpuTexture>(tiles_x, tiles_y, checker.data(), false);

  // Box (frame O at the top-face centre), hole recess and rim.
  box_sides = std::make_unique<GpuMesh>(render_detail::makeBoxSides(scene.box_size_m));
  const Eigen::Vector2d half = 0.5 * scene.box_size_m.head<2>();
  const Eigen::Vector2d hole_xy = scene.hole_center_O.head<2>();
  const double r_hole = 0.5 * scene.hole_diameter_m;
  const double r_rim = r_hole + std::max(0.0, scene.hole_rim_width_m);
  if (std::abs(hole_xy.x()) + r_rim >= half.x() || std::abs(hole_xy.y()) + r_rim >= half.y()) {
    throw Error(scene.source_file + ": hole", "the hole and its rim must lie inside the top face");
  }
  const std::vector<double> angles = render_detail::holeAngles(half, hole_xy, kHoleSegments);
  top_face =
      std::make_unique<GpuMesh>(render_detail::makeTopFaceWithHole(half, hole_xy, r_rim, angles));
  rim = std::make_unique<GpuMesh>(render_detail::makeAnnulus(hole_xy, r_hole, r_rim, angles));
  hole_wall = std::make_unique<GpuMesh>(
      render_detail::makeHoleWall(hole_xy, r_hole, scene.hole_depth_m, angles));
  hole_bottom = std::make_unique<GpuMesh>(
      render_detail::makeDisc(hole_xy, r_hole, -scene.hole_depth_m, angles));

  // Tags: quads over the whole tag image (quiet zone included) in the tag frame (z into the
  // face, so the visible side's normal is -z).
  for (const TagMarker& marker : scene.tags) {
    const render_detail::TagCells cells = render_detail::tagCells(scene.family, marker.id);
    const double extent = marker.size_m * cells.total_width / cells.width_at_border;
    const double h = 0.5 * extent;
    TagGpu tag;
    tag.id = marker.id;
    tag.T_O_tag = marker.T_O_tag;
    tag.inner_margin =
        static_cast<float>(0.5 * (cells.total_width - cells.width_at_border) / cells.total_width);
    tag.quad = std::make_unique<GpuMesh>(makeQuad({-h, -h, 0.0}, {h, -h, 0.0}, {h, h, 0.0},
                                                  {-h, h, 0.0}, -Eigen::Vector3d::UnitZ()));
    const std::vector<std::uint8_t> texels = render_detail::upsampleCells(cells, kTagPxPerCell);
    const int n = cells.total_width * kTagPxPerCell;
    tag.texture = std::make_unique<GpuTexture>(n, n, texels.data(), true);
    tags.push_back(std::move(tag));
  }

  // Arm capsules (the peg is the tool link's capsule).
  for (const Capsule& capsule : model.capsules) {
    CapsuleGpu gpu;
    gpu.body = capsule.body;
    gpu.T_body_capsule = capsule.T_body_capsule;
    gpu.peg = capsule.link_name == kPegLink;
    gpu.mesh =
        std::make_unique<GpuMesh>(render_detail::makeCapsule(capsule.radius, capsule.length));
    capsules.push_back(std::move(gpu));
  }
}

SceneRenderer::SceneRenderer(const RobotModel& model, const Scene& scene)
    : impl_(std::make_unique<Impl>()) {
  impl_->model = model;
  impl_->scene = scene;
  render_detail::GlScope scope;
  try {
    impl_->build();
  } catch (...) {
    impl_.reset();  // GL objects die while the context is current
    throw;
  }
}

SceneRenderer::~SceneRenderer() {
  if (!impl_) return;
  render_detail::GlScope scope;
  impl_.reset();
}

const Scene& SceneRenderer::scene() const { return impl_->scene; }

RenderOptions loopRenderOptions() {
  RenderOptions options;
  options.supersample = 1;
  options.fast_noise = true;
  options.fast_remap = true;
  options.want_rgb = true;
  options.want_depth = false;
  options.want_labels = false;
  return options;
}

RenderResult SceneRenderer::render(const CameraModel& cam, const Eigen::Isometry3d& T_W_C,
                                   const VectorN& q, const RenderOptions& options) const {
  RenderResult result;
  render(cam, T_W_C, q, options, &result);
  return result;
}

void SceneRenderer::render(const CameraModel& cam, const Eigen::Isometry3d& T_W_C, const VectorN& q,
                           const RenderOptions& options, RenderResult* result) const {
  if (result == nullptr) throw Error("render: result", "expected a RenderResult to fill");
  render_detail::validateCameraAndOptions(cam, options);
  if (!T_W_C.matrix().allFinite()) throw Error("render: T_W_C", "expected a finite pose");
  if (!q.allFinite()) throw Error("render: q", "expected finite joint angles");
  const Impl& s = *impl_;
  const Eigen::Isometry3d T_C_W = T_W_C.inverse();
  const Eigen::Isometry3d T_C_O = T_C_W * s.scene.T_W_O;

  std::vector<DrawItem> items;
  DrawItem floor;
  floor.mesh = s.floor.get();
  floor.T_C_model = T_C_W;
  floor.albedo = kFloorAlbedo;
  floor.texture = s.floor_texture.get();
  floor.label = kLabelFloor;
  items.push_back(floor);

  DrawItem box;
  box.T_C_model = T_C_O;
  box.albedo = kBoxAlbedo;
  box.label = kLabelBox;
  box.push_back = true;  // tags are coplanar decals on its faces
  box.mesh = s.box_sides.get();
  items.push_back(box);
  box.mesh = s.top_face.get();
  items.push_back(box);

  DrawItem part;
  part.T_C_model = T_C_O;
  part.mesh = s.rim.get();
  part.albedo = kRimAlbedo;
  part.label = kLabelHoleRim;
  items.push_back(part);
  part.mesh = s.hole_wall.get();
  part.albedo = kHoleWallAlbedo;
  part.label = kLabelHole;
  items.push_back(part);
  part.mesh = s.hole_bottom.get();
  part.albedo = kHoleBottomAlbedo;
  items.push_back(part);

  for (const Impl::TagGpu& tag : s.tags) {
    DrawItem item;
    item.mesh = tag.quad.get();
    item.T_C_model = T_C_O * tag.T_O_tag;
    item.albedo = kTagAlbedo;
    item.texture = tag.texture.get();
    item.label = kLabelBox;
    item.inner_margin = tag.inner_margin;
    item.inner_label = static_cast<std::uint16_t>(kLabelTagBase + tag.id);
    items.push_back(item);
  }

  if (options.draw_robot) {
    RobotData data;
    forwardKinematics(s.model, data, q);
    for (const Impl::CapsuleGpu& capsule : s.capsules) {
      const Eigen::Isometry3d T_W_body =
          capsule.body >= 0 ? data.T_W_body[capsule.body] : Eigen::Isometry3d::Identity();
      DrawItem item;
      item.mesh = capsule.mesh.get();
      item.T_C_model = T_C_W * options.T_W_robot * T_W_body * capsule.T_body_capsule;
      item.albedo = capsule.peg ? kPegAlbedo : kArmAlbedo;
      item.label = capsule.peg ? kLabelPeg : kLabelArm;
      items.push_back(item);
    }
  }

  render_detail::FrameSpec frame;
  frame.light_C = T_C_W.linear() * kTowardLight_W;
  frame.ambient = kAmbient;
  frame.background = Eigen::Vector3f::Zero();

  {
    render_detail::GlScope scope;
    render_detail::rasterize(cam, options, frame, items, result);
  }
  result->T_C_W = T_C_W;
  result->T_C_O = T_C_O;
  result->T_C_H = T_C_O * s.scene.T_O_H();
  result->T_C_tag.clear();
  for (const TagMarker& tag : s.scene.tags) result->T_C_tag[tag.id] = T_C_O * tag.T_O_tag;
}

}  // namespace samfov
