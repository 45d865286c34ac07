#pragma once
// Test helper: tag images that neither samfov's renderer (src/samfov/render) nor its other test
// rasteriser (synthetic_tag.hpp) drew. A tag36h11 tag (bit pattern from libapriltag's own
// apriltag_to_image) is warped by an exact homography into a pinhole image, each pixel the
// average of S x S point sub-samples (S >= 2) over the pixel's area, optionally blurred by a
// Gaussian, with Gaussian noise added and the result rounded to 8 bits. The background is a
// smooth grey clutter, the tag's grey levels vary per image. Pixel convention: OpenCV's, the
// centre of the top-left pixel is (0, 0), so pixel (c, r) covers [c - 0.5, c + 0.5] x
// [r - 0.5, r + 0.5]. The true corners are the homography's images of the black square's
// corners. Deterministic: everything random comes from the seed.
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <random>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "samfov/perception/apriltag_detector.hpp"

namespace samfov::test::independent {

struct TagPattern {
  int cells = 0;            // total_width: 10 for tag36h11 (1 white + 1 black + 6 data + ...)
  int black_cells = 0;      // width_at_border: 8, the black square
  std::vector<bool> white;  // row-major, cells x cells
};

inline TagPattern tag36h11Pattern(int id) {
  apriltag_family_t* family = tag36h11_create();
  image_u8_t* im = apriltag_to_image(family, id);
  TagPattern p;
  p.cells = im->width;
  p.black_cells = family->width_at_border;
  for (int r = 0; r < im->height; ++r) {
    for (int c = 0; c < im->width; ++c) p.white.push_back(im->buf[r * im->stride + c] > 127);
  }
  // libapriltag.so does not export image_u8_destroy; it frees the buffer, then the struct.
  std::free(im->buf);
  std::free(im);
  tag36h11_destroy(family);
  return p;
}

struct Camera {
  int width = 640, height = 480;
  double f = 600.0, cx = 319.5, cy = 239.5;
};

struct ImageSpec {
  int id = 0;
  int supersample = 2;                      // S: S x S sub-samples per pixel, averaged
  double blur_sigma = 0.0;                  // px, Gaussian, before the noise; 0 = none
  double noise_sigma = 2.0;                 // grey levels
  double min_px = 40.0, max_px = 55.0;      // black square's mean side in the image
  double min_range = 0.6, max_range = 2.0;  // m
  double max_tilt_deg = 60.0;
  unsigned seed = 1;
};

struct TagImage {
  std::vector<std::uint8_t> pixels;
  int width = 0, height = 0;
  int id = 0;
  double range_m = 0.0, tilt_deg = 0.0, side_px = 0.0;
  /// Black-square corners in the image, in tag-frame order (-,-), (+,-), (+,+), (-,+).
  std::array<Eigen::Vector2d, 4> corners;
  GrayImageView view() const { return {pixels.data(), width, height, width}; }
};

/// A tag's pose: range (m), black-square side facing the camera (px), tilt about the in-plane
/// axis at axis_angle, roll about the tag's normal (rad), and where its centre is in the image.
struct TagPose {
  double range = 1.0, side_px = 48.0, tilt = 0.0, axis_angle = 0.0, roll = 0.0;
  double u = 320.0, v = 240.0;
};

inline TagImage renderTagImage(const ImageSpec& spec, const TagPose& pose, std::mt19937& rng,
                               const Camera& cam = {});

/// One tag image per spec; the pose (range, tilt about a random in-plane axis, roll, position in
/// the image) and grey levels are drawn from spec.seed.
inline TagImage makeTagImage(const ImageSpec& spec, const Camera& cam = {}) {
  std::mt19937 rng(spec.seed);
  auto uniform = [&](double a, double b) {
    return std::uniform_real_distribution<double>(a, b)(rng);
  };
  TagPose pose;
  pose.range = uniform(spec.min_range, spec.max_range);
  pose.side_px = uniform(spec.min_px, spec.max_px);
  pose.tilt = uniform(0.0, spec.max_tilt_deg) * M_PI / 180.0;
  pose.axis_angle = uniform(0.0, 2.0 * M_PI);
  pose.roll = uniform(0.0, 2.0 * M_PI);
  pose.u = uniform(0.3, 0.7) * cam.width;
  pose.v = uniform(0.3, 0.7) * cam.height;
  return renderTagImage(spec, pose, rng, cam);
}

/// The image of the tag at `pose`; grey levels and noise from `rng`.
inline TagImage renderTagImage(const ImageSpec& spec, const TagPose& pose, std::mt19937& rng,
                               const Camera& cam) {
  auto uniform = [&](double a, double b) {
    return std::uniform_real_distribution<double>(a, b)(rng);
  };
  const TagPattern pattern = tag36h11Pattern(spec.id);
  TagImage out;
  out.width = cam.width;
  out.height = cam.height;
  out.id = spec.id;
  const double range = pose.range, side_px = pose.side_px, tilt = pose.tilt;
  const double axis_angle = pose.axis_angle, roll = pose.roll, u = pose.u, v = pose.v;
  // Side in metres such that the square's side is side_px at this range facing the camera; the
  // tilt shortens one direction by about cos(tilt).
  const double size_m = side_px * range / cam.f;
  const Eigen::Vector3d t((u - cam.cx) / cam.f * range, (v - cam.cy) / cam.f * range, range);
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(axis_angle), std::sin(axis_angle), 0.0)) *
       Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()))
          .toRotationMatrix();
  Eigen::Matrix3d K;
  K << cam.f, 0, cam.cx, 0, cam.f, cam.cy, 0, 0, 1;
  // Tag plane point (x, y) in cells, the black square spanning [-black/2, black/2]^2.
  const double cell_m = size_m / pattern.black_cells;
  Eigen::Matrix3d Rt;
  Rt.col(0) = R.col(0) * cell_m;
  Rt.col(1) = R.col(1) * cell_m;
  Rt.col(2) = t;
  const Eigen::Matrix3d H = K * Rt;
  const Eigen::Matrix3d Hinv = H.inverse();
  const double half_black = 0.5 * pattern.black_cells, half_total = 0.5 * pattern.cells;
  const std::array<Eigen::Vector2d, 4> square = {
      Eigen::Vector2d(-half_black, -half_black), Eigen::Vector2d(half_black, -half_black),
      Eigen::Vector2d(half_black, half_black), Eigen::Vector2d(-half_black, half_black)};
  for (int k = 0; k < 4; ++k) out.corners[k] = (H * square[k].homogeneous()).hnormalized();
  out.range_m = range;
  out.tilt_deg = tilt * 180.0 / M_PI;
  out.side_px = side_px;

  const double dark = uniform(15.0, 60.0), light = uniform(170.0, 235.0);
  const double bg0 = uniform(80.0, 150.0), bg_phase = uniform(0.0, 6.0);
  std::vector<double> image(static_cast<std::size_t>(cam.width) * cam.height);
  for (int r = 0; r < cam.height; ++r) {
    for (int c = 0; c < cam.width; ++c) {
      image[static_cast<std::size_t>(r) * cam.width + c] =
          bg0 + 35.0 * std::sin(c / 41.0 + bg_phase) * std::cos(r / 29.0 - bg_phase);
    }
  }
  // The pattern's bounding box in the image, +2 px.
  double umin = 1e9, umax = -1e9, vmin = 1e9, vmax = -1e9;
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      const Eigen::Vector2d p =
          (H * Eigen::Vector3d(sx * half_total, sy * half_total, 1.0)).hnormalized();
      umin = std::min(umin, p.x()), umax = std::max(umax, p.x());
      vmin = std::min(vmin, p.y()), vmax = std::max(vmax, p.y());
    }
  }
  const int c0 = std::max(0, static_cast<int>(std::floor(umin)) - 2);
  const int c1 = std::min(cam.width - 1, static_cast<int>(std::ceil(umax)) + 2);
  const int r0 = std::max(0, static_cast<int>(std::floor(vmin)) - 2);
  const int r1 = std::min(cam.height - 1, static_cast<int>(std::ceil(vmax)) + 2);
  const int S = std::max(1, spec.supersample);
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      double& pixel = image[static_cast<std::size_t>(r) * cam.width + c];
      double sum = 0.0;
      for (int j = 0; j < S; ++j) {
        for (int i = 0; i < S; ++i) {
          const Eigen::Vector3d q =
              Hinv * Eigen::Vector3d(c - 0.5 + (i + 0.5) / S, r - 0.5 + (j + 0.5) / S, 1.0);
          const double gx = q.x() / q.z() + half_total, gy = q.y() / q.z() + half_total;
          if (gx >= 0.0 && gy >= 0.0 && gx < pattern.cells && gy < pattern.cells) {
            const int tx = static_cast<int>(gx), ty = static_cast<int>(gy);
            sum += pattern.white[static_cast<std::size_t>(ty) * pattern.cells + tx] ? light : dark;
          } else {
            sum += pixel;
          }
        }
      }
      pixel = sum / (S * S);
    }
  }
  if (spec.blur_sigma > 0.0) {
    const int radius = static_cast<int>(std::ceil(3.5 * spec.blur_sigma));
    std::vector<double> kernel(2 * radius + 1);
    double ksum = 0.0;
    for (int k = -radius; k <= radius; ++k) {
      kernel[k + radius] = std::exp(-0.5 * k * k / (spec.blur_sigma * spec.blur_sigma));
      ksum += kernel[k + radius];
    }
    for (double& k : kernel) k /= ksum;
    std::vector<double> tmp(image.size());
    auto at = [&](const std::vector<double>& im, int c, int r) {
      c = std::clamp(c, 0, cam.width - 1);
      r = std::clamp(r, 0, cam.height - 1);
      return im[static_cast<std::size_t>(r) * cam.width + c];
    };
    for (int r = 0; r < cam.height; ++r) {
      for (int c = 0; c < cam.width; ++c) {
        double s = 0.0;
        for (int k = -radius; k <= radius; ++k) s += kernel[k + radius] * at(image, c + k, r);
        tmp[static_cast<std::size_t>(r) * cam.width + c] = s;
      }
    }
    for (int r = 0; r < cam.height; ++r) {
      for (int c = 0; c < cam.width; ++c) {
        double s = 0.0;
        for (int k = -radius; k <= radius; ++k) s += kernel[k + radius] * at(tmp, c, r + k);
        image[static_cast<std::size_t>(r) * cam.width + c] = s;
      }
    }
  }
  std::normal_distribution<double> noise(0.0, spec.noise_sigma);
  out.pixels.resize(image.size());
  for (std::size_t i = 0; i < image.size(); ++i) {
    const double value = image[i] + (spec.noise_sigma > 0.0 ? noise(rng) : 0.0);
    out.pixels[i] = static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
  }
  return out;
}

}  // namespace samfov::test::independent
