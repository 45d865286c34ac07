#pragma once
/// @file
/// Sensor effects applied after the optics (private, no GL): linear motion blur, seeded Gaussian
/// noise and quantisation to 8 bits.

#include <array>
#include <cstdint>
#include <vector>

#include "samfov/render/scene_renderer.hpp"

namespace samfov::render_detail {

/// Float images of the motion blur, kept by the caller so that frames reuse them.
struct EffectsScratch {
  std::vector<float> rgb, blurred;
};

/// Fills result->gray (and result->rgb if options.want_rgb, else empties it) from packed RGB8
/// pixels (r | g << 8 | b << 16, one per `stride` words, exposure already applied): blur (if
/// options.motion_blur_px > 0), then one noise sample per pixel shared by R, G, B and grey (if
/// options.noise_std > 0; GaussianStream, or FastGaussianStream with options.fast_noise), then
/// rounding and clipping to [0, 255]. `scratch` is used only by the blur.
void applySensorEffects(const std::uint32_t* packed_rgb, std::size_t stride, int width, int height,
                        const RenderOptions& options, RenderResult* result,
                        EffectsScratch* scratch);
/// The same from RGBA8 bytes (r, g, b, a per pixel, 4 bytes a pixel).
void applySensorEffects(const std::uint8_t* rgba8, int width, int height,
                        const RenderOptions& options, RenderResult* result,
                        EffectsScratch* scratch);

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

/// The loop mode's N(0, 1) stream (RenderOptions::fast_noise), ~10x cheaper than GaussianStream:
/// each sample is an entry of a fixed table of kTableSize normal quantiles (the inverse normal CDF
/// at (i + 0.5) / kTableSize, rescaled to unit variance), picked by 12 bits of a SplitMix64 word
/// (5 samples per 64-bit draw). A given seed gives the same sequence on every run. The price: the
/// samples take 4096 values and the tails stop at +-3.7 sigma, invisible at a few grey levels of
/// sensor noise (and real sensor noise is not exactly Gaussian in its tails either).
class FastGaussianStream {
 public:
  static constexpr int kBits = 12;
  static constexpr int kTableSize = 1 << kBits;
  static constexpr int kPerDraw = 64 / kBits;

  explicit FastGaussianStream(std::uint64_t seed)
      : state_(seed ^ 0xD1B54A32D192ED03ull), table_(table().data()) {}
  float next() {
    if (left_ == 0) {
      bits_ = nextBits();
      left_ = kPerDraw;
    }
    const float value = table_[bits_ & (kTableSize - 1)];
    bits_ >>= kBits;
    --left_;
    return value;
  }
  /// The quantile table (built once, on first use; symmetric, mean 0, variance 1).
  static const std::array<float, kTableSize>& table();

 private:
  std::uint64_t nextBits();
  std::uint64_t state_;
  const float* table_;
  std::uint64_t bits_ = 0;
  int left_ = 0;
};

}  // namespace samfov::render_detail
