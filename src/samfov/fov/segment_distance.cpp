#include "samfov/fov/segment_distance.hpp"

#include <algorithm>

namespace samfov::fov {
namespace {
double clamp01(double x) { return std::min(1.0, std::max(0.0, x)); }
}  // namespace

SegmentClosestPoints closestPointsOfSegments(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                             const Eigen::Vector3d& q0,
                                             const Eigen::Vector3d& q1) noexcept {
  constexpr double kEps = 1e-18;  // squared length below which a segment is a point (m^2)
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  if (a <= kEps && e <= kEps) {
    // Both points.
  } else if (a <= kEps) {
    t = clamp01(f / e);
  } else {
    const double c = d1.dot(r);
    if (e <= kEps) {
      s = clamp01(-c / a);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;  // >= 0; 0 when parallel
      // Closest point on the infinite lines, clamped to segment 1 (any s when parallel: 0).
      s = denom > kEps * a * e ? clamp01((b * f - c * e) / denom) : 0.0;
      t = (b * s + f) / e;
      // Clamp t and recompute s for the clamped t.
      if (t < 0.0) {
        t = 0.0;
        s = clamp01(-c / a);
      } else if (t > 1.0) {
        t = 1.0;
        s = clamp01((b - c) / a);
      }
    }
  }
  SegmentClosestPoints out;
  out.s = s;
  out.t = t;
  out.p = p0 + s * d1;
  out.q = q0 + t * d2;
  out.distance = (out.p - out.q).norm();
  return out;
}

}  // namespace samfov::fov
