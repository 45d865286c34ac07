// Planar calibration targets: chessboard and AprilTag-grid textures and their renderer.
#include <cmath>

#include "samfov/core/error.hpp"
#include "samfov/perception/camera_model.hpp"
#include "samfov/render/gl_context.hpp"
#include "samfov/render/mesh_builder.hpp"
#include "samfov/render/raster_pipeline.hpp"
#include "samfov/render/scene_renderer.hpp"
#include "samfov/render/tag_image.hpp"

namespace samfov {
namespace {

// Printed black and white, away from 0 and 255 so that noise is not clipped.
constexpr std::uint8_t kBlack = 20;
constexpr std::uint8_t kWhite = 235;

int marginTexels(double margin_m, double texel_m) {
  return static_cast<int>(std::lround(std::max(0.0, margin_m) / texel_m));
}

void checkChessboard(int squares_x, int squares_y, double square_m, int px_per_square) {
  if (squares_x < 2 || squares_y < 2 || squares_x > 64 || squares_y > 64) {
    throw Error("render: chessboard", "expected 2..64 squares per side");
  }
  if (!(square_m > 0.0 && std::isfinite(square_m))) {
    throw Error("render: chessboard", "expected a positive square size");
  }
  if (px_per_square < 2 || px_per_square > 256) {
    throw Error("render: chessboard", "expected 2..256 texels per square");
  }
}

}  // namespace

PlanarTexture makeChessboardTexture(int squares_x, int squares_y, double square_m, double margin_m,
                                    int px_per_square) {
  checkChessboard(squares_x, squares_y, square_m, px_per_square);
  const double texel = square_m / px_per_square;
  const int margin = marginTexels(margin_m, texel);
  PlanarTexture tex;
  tex.width = squares_x * px_per_square + 2 * margin;
  tex.height = squares_y * px_per_square + 2 * margin;
  tex.width_m = tex.width * texel;
  tex.height_m = tex.height * texel;
  tex.gray.assign(static_cast<std::size_t>(tex.width) * tex.height, kWhite);
  for (int r = 0; r < squares_y * px_per_square; ++r) {
    for (int c = 0; c < squares_x * px_per_square; ++c) {
      if ((r / px_per_square + c / px_per_square) % 2 == 0) {
        tex.gray[static_cast<std::size_t>(r + margin) * tex.width + c + margin] = kBlack;
      }
    }
  }
  return tex;
}

std::vector<Eigen::Vector3d> chessboardCornersInTarget(int squares_x, int squares_y,
                                                       double square_m, double margin_m) {
  constexpr int kPx = 32;  // margins are whole texels of makeChessboardTexture's default
  checkChessboard(squares_x, squares_y, square_m, kPx);
  const double texel = square_m / kPx;
  const double margin = marginTexels(margin_m, texel) * texel;
  std::vector<Eigen::Vector3d> corners;
  for (int j = 1; j < squares_y; ++j) {
    for (int i = 1; i < squares_x; ++i) {
      corners.emplace_back(margin + i * square_m, margin + j * square_m, 0.0);
    }
  }
  return corners;
}

namespace {
struct GridLayout {
  render_detail::TagCells first;
  double texel_m = 0.0;
  int tag_px = 0, spacing_px = 0, margin_px = 0, border_cells = 0;
};

GridLayout gridLayout(const AprilGridSpec& spec) {
  if (spec.rows < 1 || spec.cols < 1 || spec.rows * spec.cols > 4096) {
    throw Error("render: aprilgrid", "expected 1..4096 tags");
  }
  if (!(spec.tag_size_m > 0.0) || !(spec.spacing_m >= 0.0) || !(spec.margin_m >= 0.0)) {
    throw Error("render: aprilgrid", "expected tag_size_m > 0, spacing_m >= 0, margin_m >= 0");
  }
  if (spec.px_per_cell < 1 || spec.px_per_cell > 64) {
    throw Error("render: aprilgrid", "expected 1..64 texels per cell");
  }
  GridLayout layout;
  layout.first = render_detail::tagCells(spec.family, spec.first_id);
  // Validates the last id too.
  render_detail::tagCells(spec.family, spec.first_id + spec.rows * spec.cols - 1);
  layout.texel_m = spec.tag_size_m / (layout.first.width_at_border * spec.px_per_cell);
  layout.tag_px = layout.first.width_at_border * spec.px_per_cell;
  layout.spacing_px = static_cast<int>(std::lround(spec.spacing_m / layout.texel_m));
  layout.margin_px = static_cast<int>(std::lround(spec.margin_m / layout.texel_m));
  layout.border_cells = (layout.first.total_width - layout.first.width_at_border) / 2;
  return layout;
}
}  // namespace

PlanarTexture makeAprilGridTexture(const AprilGridSpec& spec) {
  const GridLayout g = gridLayout(spec);
  PlanarTexture tex;
  tex.width = 2 * g.margin_px + spec.cols * g.tag_px + (spec.cols - 1) * g.spacing_px;
  tex.height = 2 * g.margin_px + spec.rows * g.tag_px + (spec.rows - 1) * g.spacing_px;
  if (tex.width > 16384 || tex.height > 16384) {
    throw Error("render: aprilgrid", "texture larger than 16384 texels; lower px_per_cell");
  }
  tex.width_m = tex.width * g.texel_m;
  tex.height_m = tex.height * g.texel_m;
  tex.gray.assign(static_cast<std::size_t>(tex.width) * tex.height, kWhite);
  for (int r = 0; r < spec.rows; ++r) {
    for (int c = 0; c < spec.cols; ++c) {
      const render_detail::TagCells cells =
          render_detail::tagCells(spec.family, spec.first_id + r * spec.cols + c);
      const int x0 =
          g.margin_px + c * (g.tag_px + g.spacing_px) - g.border_cells * spec.px_per_cell;
      const int y0 =
          g.margin_px + r * (g.tag_px + g.spacing_px) - g.border_cells * spec.px_per_cell;
      const int n = cells.total_width * spec.px_per_cell;
      for (int y = 0; y < n; ++y) {
        for (int x = 0; x < n; ++x) {
          const int tx = x0 + x, ty = y0 + y;
          if (tx < 0 || ty < 0 || tx >= tex.width || ty >= tex.height) continue;
          const std::uint8_t cell =
              cells.cells[static_cast<std::size_t>(y / spec.px_per_cell) * cells.total_width +
                          x / spec.px_per_cell];
          if (cell == 0) tex.gray[static_cast<std::size_t>(ty) * tex.width + tx] = kBlack;
        }
      }
    }
  }
  return tex;
}

std::map<int, Eigen::Isometry3d> aprilGridTagPoses(const AprilGridSpec& spec) {
  const GridLayout g = gridLayout(spec);
  std::map<int, Eigen::Isometry3d> poses;
  for (int r = 0; r < spec.rows; ++r) {
    for (int c = 0; c < spec.cols; ++c) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() = Eigen::Vector3d(
          (g.margin_px + c * (g.tag_px + g.spacing_px) + 0.5 * g.tag_px) * g.texel_m,
          (g.margin_px + r * (g.tag_px + g.spacing_px) + 0.5 * g.tag_px) * g.texel_m, 0.0);
      poses[spec.first_id + r * spec.cols + c] = T;
    }
  }
  return poses;
}

RenderResult renderPlanarTarget(const CameraModel& cam, const Eigen::Isometry3d& T_C_T,
                                const PlanarTexture& texture, const RenderOptions& options) {
  render_detail::validateCameraAndOptions(cam, options);
  if (texture.width <= 0 || texture.height <= 0 ||
      texture.gray.size() != static_cast<std::size_t>(texture.width) * texture.height) {
    throw Error("render: planar texture", "expected width*height grey texels");
  }
  if (!(texture.width_m > 0.0 && texture.height_m > 0.0 && std::isfinite(texture.width_m) &&
        std::isfinite(texture.height_m))) {
    throw Error("render: planar texture", "expected a positive metric size");
  }
  if (!T_C_T.matrix().allFinite()) throw Error("render: T_C_T", "expected a finite pose");
  RenderResult result;
  {
    render_detail::GlScope scope;
    if (texture.width > render_detail::GlContext::instance().maxTextureSize() ||
        texture.height > render_detail::GlContext::instance().maxTextureSize()) {
      throw Error("render: planar texture", "larger than GL's texture size limit");
    }
    const double w = texture.width_m, h = texture.height_m;
    const render_detail::GpuMesh quad(render_detail::makeQuad(
        {0.0, 0.0, 0.0}, {w, 0.0, 0.0}, {w, h, 0.0}, {0.0, h, 0.0}, -Eigen::Vector3d::UnitZ()));
    const render_detail::GpuTexture gpu_texture(texture.width, texture.height, texture.gray.data(),
                                                true);
    render_detail::DrawItem item;
    item.mesh = &quad;
    item.T_C_model = T_C_T;
    item.texture = &gpu_texture;
    item.lit = false;
    item.label = kLabelPlanarTarget;
    render_detail::FrameSpec frame;
    frame.background = Eigen::Vector3f::Constant(texture.background / 255.0f);
    render_detail::rasterize(cam, options, frame, {item}, &result);
  }
  result.T_C_W = Eigen::Isometry3d::Identity();
  return result;
}

}  // namespace samfov
