#pragma once
// Test helper: exact rasteriser of the box's top face (tags, hole mouth with its rim) seen by a
// camera with distortion, independent of src/samfov/render. Each pixel averages S x S sub-samples
// at OpenCV pixel coordinates; each is undistorted to a ray and intersected with the face plane.
#include <functional>
#include <random>

#include "samfov/model/scene.hpp"
#include "synthetic_tag.hpp"

namespace samfov::test {

struct FaceShading {
  double floor = 90.0;
  double box = 175.0;
  double rim = 120.0;
  double hole = 22.0;
  double tag_dark = 25.0;
  double tag_light = 230.0;
};

/// Intensity at (x, y) on the box's top face (O frame), or a negative value outside the box top.
inline double faceIntensity(const Scene& scene, const std::map<int, TagTexture>& textures,
                            const FaceShading& shade, double x, double y) {
  if (std::abs(x) > 0.5 * scene.box_size_m.x() || std::abs(y) > 0.5 * scene.box_size_m.y())
    return -1.0;
  const Eigen::Vector2d d = Eigen::Vector2d(x, y) - scene.hole_center_O.head<2>();
  const double r = 0.5 * scene.hole_diameter_m;
  if (d.norm() < r) return shade.hole;
  if (d.norm() < r + scene.hole_rim_width_m) return shade.rim;
  for (const TagMarker& tag : scene.tags) {
    const Eigen::Vector3d p_tag = tag.T_O_tag.inverse() * Eigen::Vector3d(x, y, 0.0);
    const TagTexture& tex = textures.at(tag.id);
    const double cell = tag.size_m / tex.black_cells;
    const double gx = p_tag.x() / cell + 0.5 * tex.cells, gy = p_tag.y() / cell + 0.5 * tex.cells;
    if (gx >= 0 && gy >= 0 && gx < tex.cells && gy < tex.cells) {
      return tex.texels[static_cast<int>(gy) * tex.cells + static_cast<int>(gx)] > 127
                 ? shade.tag_light
                 : shade.tag_dark;
    }
  }
  return shade.box;
}

/// An occluder: pixels inside the image polygon are painted `value` after the scene.
struct ImageOccluder {
  std::vector<Eigen::Vector2d> polygon;
  double value = 60.0;
};

inline bool insidePolygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  bool inside = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    if ((poly[i].y() > p.y()) != (poly[j].y() > p.y()) &&
        p.x() < (poly[j].x() - poly[i].x()) * (p.y() - poly[i].y()) / (poly[j].y() - poly[i].y()) +
                    poly[i].x()) {
      inside = !inside;
    }
  }
  return inside;
}

inline GrayImage renderBoxTop(const CameraModel& cam, const Scene& scene,
                              const Eigen::Isometry3d& T_C_O,
                              const std::vector<ImageOccluder>& occluders = {},
                              double noise_std = 0.0, int S = 6, const FaceShading& shade = {}) {
  std::map<int, TagTexture> textures;
  for (const TagMarker& tag : scene.tags) textures[tag.id] = tag36h11Texture(tag.id);
  GrayImage image = uniformImage(cam.width, cam.height, static_cast<std::uint8_t>(shade.floor));
  // Bounding box of the top face in the image.
  double umin = 1e9, umax = -1e9, vmin = 1e9, vmax = -1e9;
  for (double sx : {-0.5, 0.5}) {
    for (double sy : {-0.5, 0.5}) {
      Eigen::Vector2d uv;
      if (!project(cam,
                   T_C_O * Eigen::Vector3d(sx * scene.box_size_m.x(), sy * scene.box_size_m.y(), 0),
                   &uv))
        continue;
      umin = std::min(umin, uv.x());
      umax = std::max(umax, uv.x());
      vmin = std::min(vmin, uv.y());
      vmax = std::max(vmax, uv.y());
    }
  }
  const Eigen::Isometry3d T_O_C = T_C_O.inverse();
  const int c0 = std::max(0, static_cast<int>(umin) - 3),
            c1 = std::min(cam.width - 1, static_cast<int>(umax) + 3);
  const int r0 = std::max(0, static_cast<int>(vmin) - 3),
            r1 = std::min(cam.height - 1, static_cast<int>(vmax) + 3);
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      double sum = 0.0;
      for (int j = 0; j < S; ++j) {
        for (int i = 0; i < S; ++i) {
          const Eigen::Vector2d uv(c - 0.5 + (i + 0.5) / S, r - 0.5 + (j + 0.5) / S);
          const Eigen::Vector3d ray_O = T_O_C.linear() * unproject(cam, uv);
          const Eigen::Vector3d origin_O = T_O_C.translation();
          double value = shade.floor;
          if (std::abs(ray_O.z()) > 1e-12) {
            const double t = -origin_O.z() / ray_O.z();
            if (t > 0) {
              const Eigen::Vector3d p = origin_O + t * ray_O;
              const double v = faceIntensity(scene, textures, shade, p.x(), p.y());
              if (v >= 0.0) value = v;
            }
          }
          sum += value;
        }
      }
      image.pixels[r * cam.width + c] = static_cast<std::uint8_t>(std::lround(sum / (S * S)));
    }
  }
  for (const ImageOccluder& occ : occluders) {
    for (int r = 0; r < cam.height; ++r) {
      for (int c = 0; c < cam.width; ++c) {
        if (insidePolygon(occ.polygon, Eigen::Vector2d(c, r)))
          image.pixels[r * cam.width + c] = static_cast<std::uint8_t>(occ.value);
      }
    }
  }
  if (noise_std > 0.0) {
    std::mt19937 rng(7);
    std::normal_distribution<double> n(0.0, noise_std);
    for (auto& p : image.pixels)
      p = static_cast<std::uint8_t>(std::clamp(std::lround(p + n(rng)), 0L, 255L));
  }
  return image;
}

/// Camera at `range` from O's origin, `elevation` above the top face, azimuth `azimuth`, looking
/// at `target_O`; optical axes (y down in the image).
inline Eigen::Isometry3d cameraLookingAtBox(
    double range, double elevation, double azimuth,
    const Eigen::Vector3d& target_O = Eigen::Vector3d::Zero()) {
  const Eigen::Vector3d p_O =
      target_O + range * Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                                         std::cos(elevation) * std::sin(azimuth),
                                         std::sin(elevation));
  const Eigen::Vector3d z = (target_O - p_O).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d T_O_C = Eigen::Isometry3d::Identity();
  T_O_C.linear().col(0) = x;
  T_O_C.linear().col(1) = y;
  T_O_C.linear().col(2) = z;
  T_O_C.translation() = p_O;
  return T_O_C.inverse();  // T_C_O
}

}  // namespace samfov::test
