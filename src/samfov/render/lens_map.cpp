#include "samfov/render/lens_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "samfov/perception/camera_model.hpp"
#include "samfov/perception/radtan_distortion.hpp"

namespace samfov::render_detail {

bool undistortRadtan(const double d[5], double x_d, double y_d, double* x_out, double* y_out) {
  double x = x_d, y = y_d;
  for (int iteration = 0; iteration < 50; ++iteration) {
    double fx_, fy_, J[4];
    distortRadtan(d, x, y, &fx_, &fy_, J);
    const double ex = fx_ - x_d, ey = fy_ - y_d;
    const double det = J[0] * J[3] - J[1] * J[2];
    if (!(det > 1e-9)) return false;
    if (std::abs(ex) < 1e-13 && std::abs(ey) < 1e-13) {
      *x_out = x;
      *y_out = y;
      return true;
    }
    double dx = (J[3] * ex - J[1] * ey) / det;
    double dy = (-J[2] * ex + J[0] * ey) / det;
    // Damp large steps so that strong distortion does not jump to the far branch.
    const double step = std::hypot(dx, dy);
    const double max_step = 0.25 * (1.0 + std::hypot(x, y));
    if (step > max_step) {
      dx *= max_step / step;
      dy *= max_step / step;
    }
    x -= dx;
    y -= dy;
    if (!std::isfinite(x) || !std::isfinite(y)) return false;
  }
  return false;
}

LensMap buildLensMap(const CameraModel& cam, bool distort, int max_margin) {
  LensMap map;
  map.width = cam.width;
  map.height = cam.height;
  const double* d = cam.distortion.data();
  map.identity = !(distort && cam.hasDistortion());
  if (map.identity) {
    map.canvas_width = cam.width;
    map.canvas_height = cam.height;
    return map;
  }
  const std::size_t n = static_cast<std::size_t>(cam.width) * cam.height;
  map.source.assign(2 * n, LensMap::kInvalid);
  std::vector<double> undistorted(2 * n, 0.0);
  std::vector<char> valid(n, 0);
  double u_min = 0.0, u_max = cam.width - 1.0, v_min = 0.0, v_max = cam.height - 1.0;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * cam.width + u;
      double x, y;
      if (!undistortRadtan(d, (u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, &x, &y)) continue;
      const double uu = cam.fx * x + cam.cx, vv = cam.fy * y + cam.cy;
      undistorted[2 * i] = uu;
      undistorted[2 * i + 1] = vv;
      valid[i] = 1;
      u_min = std::min(u_min, uu);
      u_max = std::max(u_max, uu);
      v_min = std::min(v_min, vv);
      v_max = std::max(v_max, vv);
    }
  }
  // Whole-pixel margins with 2 px of slack for the bilinear/box footprint, capped.
  auto margin = [max_margin](double extent) {
    return std::min(max_margin, static_cast<int>(std::ceil(std::max(0.0, extent))) + 2);
  };
  map.offset_u = margin(-u_min);
  map.offset_v = margin(-v_min);
  map.canvas_width = cam.width + map.offset_u + margin(u_max - (cam.width - 1.0));
  map.canvas_height = cam.height + map.offset_v + margin(v_max - (cam.height - 1.0));
  const double lo_u = -0.5, hi_u = map.canvas_width - 0.5;
  const double lo_v = -0.5, hi_v = map.canvas_height - 0.5;
  for (std::size_t i = 0; i < n; ++i) {
    if (!valid[i]) continue;
    const double su = undistorted[2 * i] + map.offset_u;
    const double sv = undistorted[2 * i + 1] + map.offset_v;
    if (su < lo_u || su > hi_u || sv < lo_v || sv > hi_v) continue;
    map.source[2 * i] = static_cast<float>(su);
    map.source[2 * i + 1] = static_cast<float>(sv);
  }
  return map;
}

RemapTable buildRemapTable(const LensMap& map) {
  RemapTable table;
  table.width = map.width;
  table.height = map.height;
  table.canvas_width = map.canvas_width;
  table.canvas_height = map.canvas_height;
  const int cw = map.canvas_width, ch = map.canvas_height;
  table.taps.resize(static_cast<std::size_t>(map.width) * map.height);
  constexpr double kOne = 1 << RemapTable::kWeightBits;
  // One axis: the lower tap (clamped so that it and the next one are inside 0..size-1) and the
  // weight of the next one, as GL's bilinear filter with clamp-to-edge at centre-based q.
  auto axis = [](double q, int size, int* i0, std::uint16_t* w) {
    const double f = std::floor(q);
    double frac = q - f;
    int lo = static_cast<int>(f);
    if (lo < 0) {
      lo = 0;
      frac = 0.0;  // both taps clamp to texel 0
    } else if (lo >= size - 1) {
      lo = size - 2;
      frac = 1.0;  // both taps clamp to texel size - 1
    }
    *i0 = lo;
    *w = static_cast<std::uint16_t>(std::lround(frac * kOne));
  };
  for (int v = 0; v < map.height; ++v) {
    for (int u = 0; u < map.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * map.width + u;
      RemapTable::Tap& tap = table.taps[i];
      double su = u, sv = v;
      if (!map.identity) {
        su = map.source[2 * i];
        sv = map.source[2 * i + 1];
        if (su == LensMap::kInvalid) {
          tap = {RemapTable::kInvalid, 0, 0};
          continue;
        }
      }
      int x0 = 0, y0 = 0;
      axis(su, cw, &x0, &tap.wx);
      axis(sv, ch, &y0, &tap.wy);
      tap.index = static_cast<std::uint32_t>(y0) * static_cast<std::uint32_t>(cw) +
                  static_cast<std::uint32_t>(x0);
    }
  }
  return table;
}

namespace {
// Round half up and clip to [0, 255].
inline std::uint8_t toByte(float value) {
  const float v = std::min(std::max(value, 0.0f), 255.0f);
  return static_cast<std::uint8_t>(static_cast<int>(v + 0.5f));
}
}  // namespace

void remapRgba8(const std::uint8_t* canvas, const RemapTable& table, float exposure,
                const float background_rgb[3], std::uint8_t* out) {
  const std::size_t row = 4 * static_cast<std::size_t>(table.canvas_width);
  const float scale = 1.0f / static_cast<float>(1 << RemapTable::kWeightBits);
  std::uint8_t background[4] = {0, 0, 0, 255};
  for (int ch = 0; ch < 3; ++ch) background[ch] = toByte(255.0f * background_rgb[ch] * exposure);
  const std::size_t n = table.taps.size();
  for (std::size_t i = 0; i < n; ++i) {
    const RemapTable::Tap tap = table.taps[i];
    std::uint8_t* o = out + 4 * i;
    if (tap.index == RemapTable::kInvalid) {
      for (int ch = 0; ch < 4; ++ch) o[ch] = background[ch];
      continue;
    }
    const std::uint8_t* p00 = canvas + 4 * static_cast<std::size_t>(tap.index);
    const std::uint8_t* p10 = p00 + 4;
    const std::uint8_t* p01 = p00 + row;
    const std::uint8_t* p11 = p01 + 4;
    const float wx = tap.wx * scale, wy = tap.wy * scale;
#if defined(__SSE2__)
    // The scalar path's operations on the four channels at once (values are >= 0, so
    // truncation after + 0.5 rounds half up; the saturating packs clip to 255).
    const __m128i zero = _mm_setzero_si128();
    auto load = [zero](const std::uint8_t* p) {
      std::int32_t word;
      std::memcpy(&word, p, 4);
      const __m128i bytes = _mm_cvtsi32_si128(word);
      return _mm_cvtepi32_ps(_mm_unpacklo_epi16(_mm_unpacklo_epi8(bytes, zero), zero));
    };
    const __m128 c00 = load(p00), c10 = load(p10), c01 = load(p01), c11 = load(p11);
    const __m128 vx = _mm_set1_ps(wx), vy = _mm_set1_ps(wy);
    const __m128 top = _mm_add_ps(c00, _mm_mul_ps(vx, _mm_sub_ps(c10, c00)));
    const __m128 bottom = _mm_add_ps(c01, _mm_mul_ps(vx, _mm_sub_ps(c11, c01)));
    const __m128 value =
        _mm_mul_ps(_mm_add_ps(top, _mm_mul_ps(vy, _mm_sub_ps(bottom, top))), _mm_set1_ps(exposure));
    __m128i q = _mm_cvttps_epi32(_mm_add_ps(value, _mm_set1_ps(0.5f)));
    q = _mm_packs_epi32(q, q);
    q = _mm_packus_epi16(q, q);
    const std::uint32_t word = static_cast<std::uint32_t>(_mm_cvtsi128_si32(q)) | 0xFF000000u;
    std::memcpy(o, &word, 4);  // little-endian: R, G, B, A
#else
    for (int ch = 0; ch < 3; ++ch) {
      const float top = p00[ch] + wx * (static_cast<float>(p10[ch]) - p00[ch]);
      const float bottom = p01[ch] + wx * (static_cast<float>(p11[ch]) - p01[ch]);
      o[ch] = toByte((top + wy * (bottom - top)) * exposure);
    }
    o[3] = 255;
#endif
  }
}

void remapGroundTruth(const std::uint32_t* canvas, std::size_t stride, const RemapTable& table,
                      bool identity, float* depth, std::uint16_t* labels) {
  const std::size_t row = static_cast<std::size_t>(table.canvas_width);
  const std::uint16_t half = 1 << (RemapTable::kWeightBits - 1);
  const float scale = 1.0f / static_cast<float>(1 << RemapTable::kWeightBits);
  auto z_of = [](std::uint32_t bits) {
    float z;
    std::memcpy(&z, &bits, sizeof(z));
    return z;
  };
  const std::size_t n = table.taps.size();
  for (std::size_t i = 0; i < n; ++i) {
    const RemapTable::Tap tap = table.taps[i];
    if (tap.index == RemapTable::kInvalid) {
      if (depth != nullptr) depth[i] = 0.0f;
      if (labels != nullptr) labels[i] = 0;
      continue;
    }
    // The texel containing the ray's location: floor(q + 0.5) = lower tap + (frac >= 0.5).
    const std::size_t i00 = tap.index;
    const std::size_t nearest = i00 + (tap.wx >= half ? 1 : 0) + (tap.wy >= half ? row : 0);
    const std::uint32_t label = canvas[nearest * stride + 1];
    if (labels != nullptr) labels[i] = static_cast<std::uint16_t>(label);
    if (depth == nullptr) continue;
    float z = z_of(canvas[nearest * stride]);
    const std::size_t taps[4] = {i00, i00 + 1, i00 + row, i00 + row + 1};
    bool same = !identity;
    float inv[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    for (int t = 0; t < 4 && same; ++t) {
      const float zt = z_of(canvas[taps[t] * stride]);
      same = canvas[taps[t] * stride + 1] == label && zt > 0.0f;
      inv[t] = 1.0f / zt;
    }
    if (same) {
      const float wx = tap.wx * scale, wy = tap.wy * scale;
      const float top = inv[0] + wx * (inv[1] - inv[0]);
      const float bottom = inv[2] + wx * (inv[3] - inv[2]);
      z = 1.0f / (top + wy * (bottom - top));
    }
    depth[i] = z;
  }
}

}  // namespace samfov::render_detail
