#pragma once
// Test helper: an exact, independent rasteriser of one AprilTag seen by a pinhole camera.
// Each pixel averages S x S sub-samples at OpenCV pixel coordinates (centre of the top-left pixel
// = (0, 0)), each back-projected onto the tag plane through the inverse homography. The tag's
// bit pattern comes from libapriltag's own apriltag_to_image.
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>

#include <cstdlib>
#include <vector>

#include <Eigen/Dense>

#include "samfov/model/scene.hpp"
#include "samfov/perception/camera_model.hpp"
#include "samfov/perception/image_io.hpp"

namespace samfov::test {

struct TagTexture {
  int cells = 0;        // total_width (10 for tag36h11)
  int black_cells = 0;  // width_at_border (8): the tag "size" spans these
  std::vector<std::uint8_t> texels;
};

inline TagTexture tag36h11Texture(int id) {
  apriltag_family_t* family = tag36h11_create();
  image_u8_t* im = apriltag_to_image(family, id);
  TagTexture tex;
  tex.cells = im->width;
  tex.black_cells = family->width_at_border;
  for (int r = 0; r < im->height; ++r) {
    for (int c = 0; c < im->width; ++c) tex.texels.push_back(im->buf[r * im->stride + c]);
  }
  // libapriltag.so does not export image_u8_destroy; it frees the buffer, then the struct.
  std::free(im->buf);
  std::free(im);
  tag36h11_destroy(family);
  return tex;
}

/// Adds tag `tex` of black-square size `size_m` at T_C_tag into `image` (pinhole, no distortion).
/// Tag frame: libapriltag's (x right, y down as read, z into the tag).
inline void rasteriseTag(const CameraModel& cam, const Eigen::Isometry3d& T_C_tag,
                         const TagTexture& tex, double size_m, GrayImage* image, int S = 12) {
  // Homography tag plane (x, y, 1) -> pixel.
  Eigen::Matrix3d Rt;
  Rt.col(0) = T_C_tag.linear().col(0);
  Rt.col(1) = T_C_tag.linear().col(1);
  Rt.col(2) = T_C_tag.translation();
  const Eigen::Matrix3d H = cam.K() * Rt;
  const Eigen::Matrix3d Hinv = H.inverse();
  const double cell_m = size_m / tex.black_cells;
  const double half_total = 0.5 * tex.cells * cell_m;
  // Bounding box of the projected texture (+2 px).
  double umin = 1e9, umax = -1e9, vmin = 1e9, vmax = -1e9;
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      const Eigen::Vector2d uv = projectUndistorted(
          cam, T_C_tag * Eigen::Vector3d(sx * half_total * 1.3, sy * half_total * 1.3, 0));
      umin = std::min(umin, uv.x());
      umax = std::max(umax, uv.x());
      vmin = std::min(vmin, uv.y());
      vmax = std::max(vmax, uv.y());
    }
  }
  const int c0 = std::max(0, static_cast<int>(umin) - 2),
            c1 = std::min(image->width - 1, static_cast<int>(umax) + 2);
  const int r0 = std::max(0, static_cast<int>(vmin) - 2),
            r1 = std::min(image->height - 1, static_cast<int>(vmax) + 2);
  const double dark = 25.0, light = 230.0;
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      double sum = 0.0;
      int inside_count = 0;
      for (int j = 0; j < S; ++j) {
        for (int i = 0; i < S; ++i) {
          const Eigen::Vector3d uv1(c - 0.5 + (i + 0.5) / S, r - 0.5 + (j + 0.5) / S, 1.0);
          const Eigen::Vector3d xy = Hinv * uv1;
          const double x = xy.x() / xy.z(), y = xy.y() / xy.z();
          const double gx = (x + half_total) / cell_m, gy = (y + half_total) / cell_m;
          double value;
          if (gx >= 0 && gy >= 0 && gx < tex.cells && gy < tex.cells) {
            const int tx = static_cast<int>(gx), ty = static_cast<int>(gy);
            value = tex.texels[ty * tex.cells + tx] > 127 ? light : dark;
            ++inside_count;
          } else if (std::abs(x) < 1.3 * half_total && std::abs(y) < 1.3 * half_total) {
            value = light;  // white quiet zone around the tag
            ++inside_count;
          } else {
            value = image->pixels[r * image->width + c];
          }
          sum += value;
        }
      }
      if (inside_count > 0)
        image->pixels[r * image->width + c] = static_cast<std::uint8_t>(std::lround(sum / (S * S)));
    }
  }
}

/// True corners (OpenCV convention) of the tag in det->p order.
inline std::array<Eigen::Vector2d, 4> trueCorners(const CameraModel& cam,
                                                  const Eigen::Isometry3d& T_C_tag, double size_m) {
  std::array<Eigen::Vector2d, 4> out;
  const auto corners = tagCornersInTag(size_m);
  for (int k = 0; k < 4; ++k) out[k] = projectUndistorted(cam, T_C_tag * corners[k]);
  return out;
}

inline GrayImage uniformImage(int width, int height, std::uint8_t value) {
  GrayImage im;
  im.width = width;
  im.height = height;
  im.pixels.assign(static_cast<std::size_t>(width) * height, value);
  return im;
}

inline Eigen::Isometry3d poseLookingAt(double distance, double tilt_x_rad, double tilt_y_rad,
                                       double roll_rad, const Eigen::Vector2d& offset) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(tilt_x_rad, Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(tilt_y_rad, Eigen::Vector3d::UnitY()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(offset.x(), offset.y(), distance);
  return T;
}

}  // namespace samfov::test
