#include "samfov/render/lens_map.hpp"

#include <algorithm>
#include <cmath>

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

}  // namespace samfov::render_detail
