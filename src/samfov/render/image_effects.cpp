#include "samfov/render/image_effects.hpp"

#include <algorithm>
#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace samfov::render_detail {

namespace {
inline std::uint64_t splitMix64(std::uint64_t* state) {
  std::uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
}  // namespace

std::uint64_t GaussianStream::nextBits() { return splitMix64(&state_); }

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

std::uint64_t FastGaussianStream::nextBits() { return splitMix64(&state_); }

const std::array<float, FastGaussianStream::kTableSize>& FastGaussianStream::table() {
  static const std::array<float, kTableSize> quantiles = [] {
    // Newton's method on Phi(x) = p from x = 0 converges monotonically (Phi is convex below 0).
    std::array<double, kTableSize> x{};
    const int half = kTableSize / 2;
    for (int i = 0; i < half; ++i) {
      const double p = (i + 0.5) / kTableSize;
      double xi = 0.0;
      for (int iteration = 0; iteration < 100; ++iteration) {
        const double phi = 0.5 * std::erfc(-xi / std::sqrt(2.0));
        const double density = std::exp(-0.5 * xi * xi) / std::sqrt(2.0 * M_PI);
        const double step = (phi - p) / density;
        xi -= step;
        if (std::abs(step) < 1e-13) break;
      }
      x[i] = xi;
      x[kTableSize - 1 - i] = -xi;  // symmetric: the mean is exactly 0
    }
    double sum2 = 0.0;
    for (double v : x) sum2 += v * v;
    const double scale = 1.0 / std::sqrt(sum2 / kTableSize);
    std::array<float, kTableSize> table{};
    for (int i = 0; i < kTableSize; ++i) table[i] = static_cast<float>(scale * x[i]);
    return table;
  }();
  return quantiles;
}

namespace {

// Averages `samples` bilinear taps along the blur direction, centred on each pixel (the image is
// the mid-exposure one), clamping at the borders. Writes 3 floats a pixel into `out`. The taps'
// indices and weights depend on the column or the row only, so they are computed once per
// sample (the same values as per pixel, so the same result).
void motionBlur(const std::vector<float>& rgb, int width, int height, double length_px,
                double angle_rad, std::vector<float>* out_buffer) {
  const int samples = std::max(2, static_cast<int>(std::ceil(length_px)) + 1);
  const double du = std::cos(angle_rad), dv = std::sin(angle_rad);
  std::vector<float>& out = *out_buffer;
  out.assign(rgb.size(), 0.0f);
  const float weight = 1.0f / samples;
  std::vector<int> col0(width), col1(width);
  std::vector<float> col_f(width);
  for (int s = 0; s < samples; ++s) {
    const double t = length_px * (static_cast<double>(s) / (samples - 1) - 0.5);
    const double ou = t * du, ov = t * dv;
    for (int u = 0; u < width; ++u) {
      const double su = std::clamp(u + ou, 0.0, width - 1.0);
      const int u0 = std::min(static_cast<int>(su), width - 2 < 0 ? 0 : width - 2);
      col0[u] = 3 * u0;
      col1[u] = 3 * std::min(u0 + 1, width - 1);
      col_f[u] = static_cast<float>(su - u0);
    }
    for (int v = 0; v < height; ++v) {
      const double sv = std::clamp(v + ov, 0.0, height - 1.0);
      const int v0 = std::min(static_cast<int>(sv), height - 2 < 0 ? 0 : height - 2);
      const int v1 = std::min(v0 + 1, height - 1);
      const float fv = static_cast<float>(sv - v0);
      const float* row0 = &rgb[3 * static_cast<std::size_t>(v0) * width];
      const float* row1 = &rgb[3 * static_cast<std::size_t>(v1) * width];
      float* o = &out[3 * static_cast<std::size_t>(v) * width];
      for (int u = 0; u < width; ++u, o += 3) {
        const float fu = col_f[u];
        const float* a = row0 + col0[u];
        const float* b = row0 + col1[u];
        const float* c = row1 + col0[u];
        const float* d = row1 + col1[u];
        for (int ch = 0; ch < 3; ++ch) {
          const float top = a[ch] + fu * (b[ch] - a[ch]);
          const float bottom = c[ch] + fu * (d[ch] - c[ch]);
          o[ch] += weight * (top + fv * (bottom - top));
        }
      }
    }
  }
}

// Round half up and clip to [0, 255] (values are > -256, so truncation after +256.5 floors).
[[maybe_unused]] inline std::uint8_t quantise(float value) {
  const int v = static_cast<int>(value + 256.5f) - 256;
  return static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
}

// Noise, luma and quantisation of n pixels; rgb_of(i, float[3]) gives pixel i's linear RGB in
// grey levels. `Noise` is GaussianStream or FastGaussianStream (or none: sigma = 0).
template <class Noise, class RgbOf>
void quantiseAll(std::size_t n, float sigma, Noise* noise, const RgbOf& rgb_of, bool want_rgb,
                 RenderResult* result) {
  std::uint8_t* gray = result->gray.data();
  std::uint8_t* rgb = want_rgb ? result->rgb.data() : nullptr;
  float p[3];
  for (std::size_t i = 0; i < n; ++i) {
    const float e = noise != nullptr ? sigma * static_cast<float>(noise->next()) : 0.0f;
    rgb_of(i, p);
    const float luma = 0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2];
#if defined(__SSE2__)
    // The same float operations as quantise(), four lanes at once (R, G, B, grey); the
    // saturating packs clip to [0, 255].
    const __m128 value = _mm_add_ps(_mm_add_ps(_mm_set_ps(luma, p[2], p[1], p[0]), _mm_set1_ps(e)),
                                    _mm_set1_ps(256.5f));
    __m128i q = _mm_sub_epi32(_mm_cvttps_epi32(value), _mm_set1_epi32(256));
    q = _mm_packs_epi32(q, q);
    q = _mm_packus_epi16(q, q);
    const std::uint32_t bytes = static_cast<std::uint32_t>(_mm_cvtsi128_si32(q));
    gray[i] = static_cast<std::uint8_t>(bytes >> 24);
    if (rgb != nullptr) {
      rgb[3 * i] = static_cast<std::uint8_t>(bytes);
      rgb[3 * i + 1] = static_cast<std::uint8_t>(bytes >> 8);
      rgb[3 * i + 2] = static_cast<std::uint8_t>(bytes >> 16);
    }
#else
    gray[i] = quantise(luma + e);
    if (rgb != nullptr) {
      for (int ch = 0; ch < 3; ++ch) rgb[3 * i + ch] = quantise(p[ch] + e);
    }
#endif
  }
}

template <class RgbOf>
void applyNoise(std::size_t n, const RenderOptions& options, const RgbOf& rgb_of,
                RenderResult* result) {
  const float sigma = static_cast<float>(options.noise_std);
  if (!(options.noise_std > 0.0)) {
    quantiseAll<GaussianStream>(n, 0.0f, nullptr, rgb_of, options.want_rgb, result);
  } else if (options.fast_noise) {
    FastGaussianStream noise(options.seed);
    quantiseAll(n, sigma, &noise, rgb_of, options.want_rgb, result);
  } else {
    GaussianStream noise(options.seed);
    quantiseAll(n, sigma, &noise, rgb_of, options.want_rgb, result);
  }
}

// Shared by both input layouts: channel(i, ch) is pixel i's 8-bit channel ch.
template <class Channel>
void sensorEffects(const Channel& channel, int width, int height, const RenderOptions& options,
                   RenderResult* result, EffectsScratch* scratch) {
  const std::size_t n = static_cast<std::size_t>(width) * height;
  result->gray.resize(n);
  if (options.want_rgb) {
    result->rgb.resize(3 * n);
  } else {
    result->rgb.clear();
  }
  if (options.motion_blur_px > 0.0) {
    std::vector<float>& rgb = scratch->rgb;
    rgb.resize(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      for (int ch = 0; ch < 3; ++ch) rgb[3 * i + ch] = static_cast<float>(channel(i, ch));
    }
    motionBlur(rgb, width, height, options.motion_blur_px, options.motion_blur_angle_rad,
               &scratch->blurred);
    const float* blurred = scratch->blurred.data();
    applyNoise(
        n, options,
        [blurred](std::size_t i, float* p) {
          p[0] = blurred[3 * i];
          p[1] = blurred[3 * i + 1];
          p[2] = blurred[3 * i + 2];
        },
        result);
  } else {
    applyNoise(
        n, options,
        [&channel](std::size_t i, float* p) {
          p[0] = static_cast<float>(channel(i, 0));
          p[1] = static_cast<float>(channel(i, 1));
          p[2] = static_cast<float>(channel(i, 2));
        },
        result);
  }
}

}  // namespace

void applySensorEffects(const std::uint32_t* packed_rgb, std::size_t stride, int width, int height,
                        const RenderOptions& options, RenderResult* result,
                        EffectsScratch* scratch) {
  sensorEffects([packed_rgb, stride](
                    std::size_t i, int ch) { return (packed_rgb[i * stride] >> (8 * ch)) & 0xFFu; },
                width, height, options, result, scratch);
}

void applySensorEffects(const std::uint8_t* rgba8, int width, int height,
                        const RenderOptions& options, RenderResult* result,
                        EffectsScratch* scratch) {
  sensorEffects([rgba8](std::size_t i, int ch) { return rgba8[4 * i + ch]; }, width, height,
                options, result, scratch);
}

}  // namespace samfov::render_detail
