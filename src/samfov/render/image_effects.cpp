#include "samfov/render/image_effects.hpp"

#include <algorithm>
#include <cmath>

namespace samfov::render_detail {

std::uint64_t GaussianStream::nextBits() {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double GaussianStream::next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Marsaglia's polar method: uniforms in (-1, 1) from the top 53 bits.
  double x, y, s;
  do {
    x = static_cast<double>(nextBits() >> 11) * 0x1.0p-52 - 1.0;
    y = static_cast<double>(nextBits() >> 11) * 0x1.0p-52 - 1.0;
    s = x * x + y * y;
  } while (s >= 1.0 || s == 0.0);
  const double scale = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = y * scale;
  has_spare_ = true;
  return x * scale;
}

namespace {

// Averages `samples` bilinear taps along the blur direction, centred on each pixel (the image is
// the mid-exposure one), clamping at the borders.
std::vector<float> motionBlur(const std::vector<float>& rgb, int width, int height,
                              double length_px, double angle_rad) {
  const int samples = std::max(2, static_cast<int>(std::ceil(length_px)) + 1);
  const double du = std::cos(angle_rad), dv = std::sin(angle_rad);
  std::vector<float> out(rgb.size(), 0.0f);
  const float weight = 1.0f / samples;
  for (int s = 0; s < samples; ++s) {
    const double t = length_px * (static_cast<double>(s) / (samples - 1) - 0.5);
    const double ou = t * du, ov = t * dv;
    for (int v = 0; v < height; ++v) {
      const double sv = std::clamp(v + ov, 0.0, height - 1.0);
      const int v0 = std::min(static_cast<int>(sv), height - 2 < 0 ? 0 : height - 2);
      const int v1 = std::min(v0 + 1, height - 1);
      const float fv = static_cast<float>(sv - v0);
      for (int u = 0; u < width; ++u) {
        const double su = std::clamp(u + ou, 0.0, width - 1.0);
        const int u0 = std::min(static_cast<int>(su), width - 2 < 0 ? 0 : width - 2);
        const int u1 = std::min(u0 + 1, width - 1);
        const float fu = static_cast<float>(su - u0);
        float* o = &out[3 * (static_cast<std::size_t>(v) * width + u)];
        const float* a = &rgb[3 * (static_cast<std::size_t>(v0) * width + u0)];
        const float* b = &rgb[3 * (static_cast<std::size_t>(v0) * width + u1)];
        const float* c = &rgb[3 * (static_cast<std::size_t>(v1) * width + u0)];
        const float* d = &rgb[3 * (static_cast<std::size_t>(v1) * width + u1)];
        for (int ch = 0; ch < 3; ++ch) {
          const float top = a[ch] + fu * (b[ch] - a[ch]);
          const float bottom = c[ch] + fu * (d[ch] - c[ch]);
          o[ch] += weight * (top + fv * (bottom - top));
        }
      }
    }
  }
  return out;
}

// Round half up and clip to [0, 255] (values are > -256, so truncation after +256.5 floors).
inline std::uint8_t quantise(float value) {
  const int v = static_cast<int>(value + 256.5f) - 256;
  return static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
}

}  // namespace

void applySensorEffects(const std::uint32_t* packed_rgb, std::size_t stride, int width, int height,
                        const RenderOptions& options, RenderResult* result) {
  const std::size_t n = static_cast<std::size_t>(width) * height;
  result->rgb.resize(3 * n);
  result->gray.resize(n);
  std::vector<float> rgb(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t p = packed_rgb[i * stride];
    rgb[3 * i] = static_cast<float>(p & 0xFFu);
    rgb[3 * i + 1] = static_cast<float>((p >> 8) & 0xFFu);
    rgb[3 * i + 2] = static_cast<float>((p >> 16) & 0xFFu);
  }
  if (options.motion_blur_px > 0.0) {
    rgb = motionBlur(rgb, width, height, options.motion_blur_px, options.motion_blur_angle_rad);
  }
  GaussianStream noise(options.seed);
  const bool noisy = options.noise_std > 0.0;
  const float sigma = static_cast<float>(options.noise_std);
  for (std::size_t i = 0; i < n; ++i) {
    const float e = noisy ? sigma * static_cast<float>(noise.next()) : 0.0f;
    const float* p = &rgb[3 * i];
    const float luma = 0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2];
    result->gray[i] = quantise(luma + e);
    for (int ch = 0; ch < 3; ++ch) result->rgb[3 * i + ch] = quantise(p[ch] + e);
  }
}

}  // namespace samfov::render_detail
