#pragma once
/// @file
/// Sensor effects applied after the optics (private, no GL): linear motion blur, seeded Gaussian
/// noise and quantisation to 8 bits.

#include <cstdint>
#include <vector>

#include "samfov/render/scene_renderer.hpp"

namespace samfov::render_detail {

/// Fills result->rgb and result->gray from packed RGB8 pixels (r | g << 8 | b << 16, one per
/// `stride` words, exposure already applied): blur (if options.motion_blur_px > 0), then one
/// noise sample per pixel shared by R, G, B and grey (if options.noise_std > 0), then rounding
/// and clipping to [0, 255].
void applySensorEffects(const std::uint32_t* packed_rgb, std::size_t stride, int width, int height,
                        const RenderOptions& options, RenderResult* result);

/// The seeded N(0, 1) stream used for the noise (SplitMix64 + Marsaglia's polar method): identical
/// on every platform for a given seed.
class GaussianStream {
 public:
  explicit GaussianStream(std::uint64_t seed) : state_(seed ^ 0x9E3779B97F4A7C15ull) {}
  double next();

 private:
  std::uint64_t nextBits();
  std::uint64_t state_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace samfov::render_detail
